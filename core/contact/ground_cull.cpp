#include "core/contact/ground_cull.hpp"

#include <algorithm>
#include <cmath>

#include "core/algorithms/world_kinematics.hpp"

namespace anthrodyn {

namespace {
/// Does the joint keep the child origin fixed in the parent (Xj.r = 0 for every q)?
bool translationFree(JointType t) {
  return t == JointType::Fixed || t == JointType::Revolute || t == JointType::Universal || t == JointType::Euler ||
         t == JointType::Spherical;
}
}  // namespace

GroundCull::GroundCull(const Model& model, const std::vector<int>& body, const std::vector<Vec3>& centre,
                       const std::vector<double>& radius, const std::vector<char>& keep)
    : reach_(model.nbodies(), -HUGE_VAL),
      slides_(model.nbodies(), 0),
      kept_(model.nbodies(), 0),
      reached_(model.nbodies(), 1),
      world_(model.nbodies()) {
  for (size_t k = 0; k < body.size(); ++k)
    reach_[body[k]] = std::max(reach_[body[k]], centre[k].norm() + radius[k]);
  own_reach_ = reach_;
  for (int i = 0; i < model.nbodies(); ++i) {
    if (!keep.empty() && keep[i]) kept_[i] = 1;
    slides_[i] = !translationFree(model.joints[i].type);
  }
  // Leaves to roots (a parent precedes its children).
  for (int i = model.nbodies() - 1; i >= 0; --i) {
    const int p = model.parent[i];
    if (p < 0) continue;
    if (kept_[i]) kept_[p] = 1;
    if (reach_[i] == -HUGE_VAL) continue;  // nothing to reach the ground with
    const double r = slides_[i] ? HUGE_VAL : model.Xtree[i].r.norm() + reach_[i];
    reach_[p] = std::max(reach_[p], r);
  }
}

void GroundCull::reachAll() { std::fill(reached_.begin(), reached_.end(), 1); }

void GroundCull::kinematics(const Model& model, Data& data, const VecX& q, const VecX& v, const Ground& g,
                            bool keep_too) {
  // Tree by tree (a body's parent is in its group), the groups split over data.workers.
  const int groups = static_cast<int>(data.groups.size()) - 1;
  forEachPart(data.workers, groups, [&](int g0, int g1, int) {
    for (int i = data.groups[g0]; i < data.groups[g1]; ++i) {
      const int p = model.parent[i];
      bool need;
      if (p >= 0 && !reached_[p])
        need = false;  // the whole subtree is clear
      else if (keep_too && kept_[i])
        need = true;
      else if (reach_[i] == -HUGE_VAL)
        need = false;
      else if (p < 0 || slides_[i] || reach_[i] == HUGE_VAL)  // its origin is not at Xtree.r
        need = true;
      else  // the body origin, placed from the parent (Xj.r = 0): Xtree.r in the parent's coordinates
        need = !clear(g, data.X0[p].pointInverse(model.Xtree[i].r), reach_[i]);
      reached_[i] = need;
      if (need) worldPoseVelocityStep(model, data, i, q, v, world_.data());
    }
  });
}

void GroundCull::kinematicsAll(const Model& model, Data& data, const VecX& q, const VecX& v) {
  for (int i = 0; i < model.nbodies(); ++i) worldPoseVelocityStep(model, data, i, q, v, world_.data());
  reachAll();
}

}  // namespace anthrodyn
