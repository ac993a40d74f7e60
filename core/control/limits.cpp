#include "core/control/limits.hpp"

#include <algorithm>
#include <cmath>

namespace anthrodyn {

LimitActiveSet::LimitActiveSet(const Model& model)
    : coordinate_(model.nv, -1),
      candidate_(model.nv, 0),
      held_(model.nv, 0),
      law_(VecX::Zero(model.nv)),
      group_(model.nv, 0) {
  for (int k = 0; k < model.nv; ++k) coordinate_[k] = model.qIndexOfDof(k);
  const std::vector<int> body_group = bodyGroups(model);
  for (int i = 0; i < model.nbodies(); ++i)
    for (int d = 0; d < model.joints[i].nv; ++d) group_[model.idx_v[i] + d] = body_group[i];
  flipped_.assign(std::max<std::size_t>(treeGroups(model).size() - 1, 1), 0);
}

int LimitActiveSet::engage(const Model& model, const VecX& q, const VecX& v, double Tl, DofTargets& targets) {
  int n = 0;
  for (int k = 0; k < model.nv; ++k) {
    candidate_[k] = 0;
    held_[k] = 0;
    if (targets.prescribed[k] || coordinate_[k] < 0) continue;
    const double x = q[coordinate_[k]];
    double bound;
    if (x > model.upper[k] && (x - model.upper[k] > kLimitSlackQ || v[k] > kLimitSlackV)) {
      candidate_[k] = 1;
      bound = model.upper[k];
    } else if (x < model.lower[k] && (model.lower[k] - x > kLimitSlackQ || v[k] < -kLimitSlackV)) {
      candidate_[k] = -1;
      bound = model.lower[k];
    } else {
      continue;
    }
    held_[k] = 1;
    law_[k] = -(2.0 / Tl) * v[k] - (x - bound) / (Tl * Tl);
    targets.prescribed[k] = 1;
    targets.qdd[k] = law_[k];
    ++n;
  }
  return n;
}

bool LimitActiveSet::pivot(const VecX& qdd_solved, const VecX& tau_solved, DofTargets& targets) {
  std::fill(flipped_.begin(), flipped_.end(), 0);
  bool any = false;
  for (std::size_t k = 0; k < candidate_.size(); ++k) {
    const int s = candidate_[k];
    if (!s || flipped_[group_[k]]) continue;  // one flip per group: its least-index violator
    if (held_[k]) {
      // A limit can only push: its constraint force must point inward (s lambda <= 0).
      if (!(s * (tau_solved[k] - targets.tau[k]) > 0.0)) continue;
      held_[k] = 0;
      targets.prescribed[k] = 0;
    } else if (s * (qdd_solved[k] - law_[k]) > 1e-9 * (1.0 + std::abs(law_[k]))) {
      // Released, but now leaving faster than the law allows: it must be held after all.
      held_[k] = 1;
      targets.prescribed[k] = 1;
      targets.qdd[k] = law_[k];
    } else {
      continue;
    }
    flipped_[group_[k]] = 1;
    any = true;
  }
  return any;
}

}  // namespace anthrodyn
