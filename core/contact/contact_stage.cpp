#include "core/contact/contact_stage.hpp"

#include <algorithm>
#include <cmath>

#include "core/algorithms/kinematics.hpp"
#include "core/contact/compliant.hpp"

namespace anthrodyn {

ContactStage::ContactStage(const Model& full, const ReducedModel& r, const ContactShapes& shapes,
                           const PairFilter* filter)
    : r_(&r), shapes_(&shapes), filter_(filter), placed_(shapes.shapes.size()), world_(shapes.shapes.size()),
      foot_of_body_(full.nbodies(), -1) {
  for (size_t k = 0; k < shapes.shapes.size(); ++k) {
    const ContactShape& s = shapes.shapes[k];
    const Transform& X = r.X_body[s.body];  // fullbody_X_reducedbody
    placed_[k].rbody = r.body[s.body];
    placed_[k].center = X.pointInverse(s.center);
    placed_[k].axes = X.E.transpose() * s.axes;
    placed_[k].sphere = s.semi_axes.x() == s.semi_axes.y() && s.semi_axes.y() == s.semi_axes.z();
    if (s.ground) ground_shapes_.push_back(static_cast<int>(k));
    if (s.segments) segment_shapes_.push_back(static_cast<int>(k));
  }
  std::stable_sort(ground_shapes_.begin(), ground_shapes_.end(),
                   [&](int a, int b) { return placed_[a].rbody < placed_[b].rbody; });  // body order
  boxes_.resize(segment_shapes_.size());
  const int max_pairs = kPairsPerShape * static_cast<int>(segment_shapes_.size());
  broad_ = SweepAndPrune(static_cast<int>(segment_shapes_.size()), max_pairs);
  scratch_.resize(ground_shapes_.size() + max_pairs);
  recorded_.resize(scratch_.size());
  for (int b : shapes.feet) {
    foot_of_body_[b] = static_cast<int>(feet_.size());
    FootLoad f;
    f.body = b;
    feet_.push_back(f);
  }
  foot_fn_.assign(feet_.size(), 0.0);
  foot_best_.assign(feet_.size(), 0.0);
  // The ground shapes' bounding spheres on the reduced bodies; the feet are kept (footLoads).
  std::vector<int> body;
  std::vector<Vec3> centre;
  std::vector<double> radius;
  std::vector<char> keep(r.model.nbodies(), 0);
  for (int k : ground_shapes_) {
    Placed& p = placed_[k];
    p.radius = shapes.shapes[k].semi_axes.maxCoeff();
    p.foot = foot_of_body_[shapes.shapes[k].body] >= 0;
    body.push_back(p.rbody);
    centre.push_back(p.center);
    radius.push_back(p.radius);
    if (p.foot) keep[p.rbody] = 1;
  }
  cull_ = GroundCull(r.model, body, centre, radius, keep);
  // The ground shapes of each group of trees, for groundContactsByGroup: a contiguous run of
  // ground_shapes_ (in body order; the human scenes list the foot spheres after the segments).
  const std::vector<int> groups = treeGroups(r.model);
  group_shape_.resize(groups.size());
  size_t i = 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    while (i < ground_shapes_.size() && placed_[ground_shapes_[i]].rbody < groups[g]) ++i;
    group_shape_[g] = static_cast<int>(i);
  }
  group_shape_.back() = static_cast<int>(ground_shapes_.size());
  group_count_.assign(groups.size() - 1, 0);
  // The runs of ground shapes on one reduced body, group by group (groupForces).
  group_run_.assign(groups.size(), 0);
  for (size_t grp = 0; grp + 1 < groups.size(); ++grp) {
    group_run_[grp] = static_cast<int>(runs_.size());
    for (int k = group_shape_[grp]; k < group_shape_[grp + 1]; ++k) {
      const Placed& p = placed_[ground_shapes_[k]];
      if (k == group_shape_[grp] || runs_.back().rbody != p.rbody) runs_.push_back({p.rbody, k, k, false});
      runs_.back().s1 = k + 1;
      runs_.back().foot = runs_.back().foot || p.foot;
    }
  }
  group_run_.back() = static_cast<int>(runs_.size());
}

bool ContactStage::active(const Ground& g, const ContactSettings& s) const {
  return (g.enabled && !ground_shapes_.empty()) ||
         ((s.self_collision || s.body_collision) && segment_shapes_.size() > 1);
}

void ContactStage::clearRecord() {
  recorded_count_ = 0;
  for (FootLoad& f : feet_) {
    f.force.setZero();
    f.cop.setZero();
    f.contacts = 0;
  }
}

void ContactStage::kinematics(Data& data, const VecX& q, const VecX& v, const Ground& ground,
                              const ContactSettings& s, bool record, bool all) {
  if (all || segmentsOn(s) || !ground.enabled) {
    cull_.kinematicsAll(r_->model, data, q, v);
  } else {
    cull_.kinematics(r_->model, data, q, v, ground, record);
  }
}

void ContactStage::placeShape(const Data& data, int k, const Vec3& centre) {
  const Placed& p = placed_[k];
  WorldShape& w = world_[k];
  w.c = centre;
  if (!p.sphere) w.R = data.X0[p.rbody].E.transpose() * p.axes;  // X0 = body_X_world
  w.a = shapes_->shapes[k].semi_axes;
}

void ContactStage::placeShapes(const Data& data) {
  for (size_t k = 0; k < placed_.size(); ++k)
    placeShape(data, static_cast<int>(k), data.X0[placed_[k].rbody].pointInverse(placed_[k].center));
}

void ContactStage::setGroundContact(Contact& o, int k, const ContactGeometry& c) const {
  o.body = shapes_->shapes[k].body;
  o.other = -1;
  o.shape = k;
  o.other_shape = -1;
  o.point = c.point;
  o.normal = c.normal;
  o.depth = c.depth;
}

int ContactStage::groundContacts(const Data& data, const Ground& g, std::vector<Contact>& out, int n, bool placed,
                                 bool record, int s0, int s1) {
  for (int i = s0; i < s1; ++i) {
    const int k = ground_shapes_[i];
    const Placed& p = placed_[k];
    if (!cull_.reached(p.rbody)) continue;  // its body's subtree is clear of the ground
    const Vec3 centre = placed ? world_[k].c : data.X0[p.rbody].pointInverse(p.center);
    if (!(record && p.foot) && GroundCull::clear(g, centre, p.radius)) continue;  // footLoads needs the feet's
    if (!placed) placeShape(data, k, centre);
    const ContactGeometry c = shapeGroundContact(world_[k], g);
    if (!(c.depth > 0.0)) continue;
    setGroundContact(out[n++], k, c);
  }
  return n;
}

int ContactStage::segmentContacts(const ContactSettings& s, std::vector<Contact>& out, int n) {
  if (!filter_ || !(s.self_collision || s.body_collision)) return n;
  const int m = static_cast<int>(segment_shapes_.size());
  for (int i = 0; i < m; ++i) {
    const WorldShape& w = world_[segment_shapes_[i]];
    const Vec3 e = w.halfExtent();
    boxes_[i].lo = w.c - e;
    boxes_[i].hi = w.c + e;
  }
  const std::vector<ContactShape>& sh = shapes_->shapes;
  const int pairs = broad_.update(boxes_, m, [&](int i, int j) {
    const int a = sh[segment_shapes_[i]].body, b = sh[segment_shapes_[j]].body;
    return a != b && filter_->allowed(a, b, s.self_collision, s.body_collision);
  });
  for (int k = 0; k < pairs; ++k) {
    const int ia = segment_shapes_[broad_.pairs()[k].first], ib = segment_shapes_[broad_.pairs()[k].second];
    ContactGeometry c;
    if (!shapeShapeContact(world_[ia], world_[ib], 0.0, c) || !(c.depth > 0.0)) continue;
    Contact& o = out[n++];
    o.body = sh[ia].body;
    o.other = sh[ib].body;
    o.shape = ia;
    o.other_shape = ib;
    o.point = c.point;
    o.normal = c.normal;
    o.depth = c.depth;
  }
  return n;
}

Vec3 ContactStage::pointVelocity(int rbody, const Vec3& p) const {
  const WorldMotion& B = cull_.world(rbody);
  return B.u + B.w.cross(p - B.r);
}

void ContactStage::forces(const Data& data, const Ground& g, const ContactSettings& s, std::vector<Contact>& out,
                          int k0, int k1, ExternalForces& fext, bool record) const {
  for (int k = k0; k < k1; ++k) {
    Contact& c = out[k];
    const int ra = placed_[c.shape].rbody;
    const Vec3 pa = data.X0[ra].point(c.point);  // the contact point in A's (reduced) body
    Vec3 v_rel = pointVelocity(ra, c.point);
    int rb = -1;
    Vec3 pb = Vec3::Zero();
    if (c.other_shape >= 0) {
      rb = placed_[c.other_shape].rbody;
      pb = data.X0[rb].point(c.point);
      v_rel -= pointVelocity(rb, c.point);
    }
    const double mu = c.other_shape >= 0 ? s.friction : g.friction;
    const CompliantForce f = compliantContactForce(s.compliant, mu, c.depth, c.normal, v_rel);
    if (record) {  // the outputs' point forces (Simulator outputForces)
      c.point_body = r_->X_body[c.body].point(pa);
      if (rb >= 0) c.other_point_body = r_->X_body[c.other].point(pb);
    }
    c.normal_force = f.normal;
    c.friction = f.friction;
    const Vec3 F = c.force();
    fext[ra] += pointForceOnBody(data.X0[ra], pa, F);
    if (rb >= 0) fext[rb] += pointForceOnBody(data.X0[rb], pb, -F);
  }
}

void ContactStage::footLoads(const Ground& g) {
  // One pass over the contacts and one over the ground shapes, each to its foot through
  // foot_of_body_ (O(contacts + shapes), not O(feet x contacts): a scene of 100 humans has
  // 200 feet); per foot the sums run in contact order, as before.
  for (size_t f = 0; f < feet_.size(); ++f) {
    feet_[f].force.setZero();
    feet_[f].cop.setZero();
    feet_[f].contacts = 0;
    foot_fn_[f] = 0.0;
  }
  for (int k = 0; k < recorded_count_; ++k) {
    const Contact& c = recorded_[k];
    const int fi = c.other >= 0 ? -1 : foot_of_body_[c.body];
    if (fi < 0) continue;
    FootLoad& f = feet_[fi];
    f.force += c.force();
    f.cop += c.normal_force * c.point;
    foot_fn_[fi] += c.normal_force;
    ++f.contacts;
  }
  // unloaded: the foot's ground shape closest to the ground (foot_best_: its height so far)
  bool unloaded = false;
  for (size_t f = 0; f < feet_.size(); ++f) {
    if (foot_fn_[f] > 0.0)
      feet_[f].cop /= foot_fn_[f];
    else
      unloaded = true;
    foot_best_[f] = HUGE_VAL;
  }
  if (unloaded) {
    for (int k : ground_shapes_) {
      const int fi = foot_of_body_[shapes_->shapes[k].body];
      if (fi < 0 || foot_fn_[fi] > 0.0) continue;
      const ContactGeometry c = shapeGroundContact(world_[k], g);
      if (-c.depth < foot_best_[fi]) {
        foot_best_[fi] = -c.depth;
        feet_[fi].cop = c.point;
      }
    }
  }
  for (FootLoad& f : feet_) f.cop -= g.distance(f.cop) * g.normal;  // onto the ground plane
}

int ContactStage::collide(const Data& data, const Ground& ground, const ContactSettings& s, std::vector<Contact>& out,
                          bool record) {
  const bool segments = segmentsOn(s);
  if (segments) placeShapes(data);  // the broad phase boxes every segment shape
  int n = 0;
  if (ground.enabled) n = groundContacts(data, ground, out, n, segments, record, 0, groundShapeCount());
  return segmentContacts(s, out, n);
}

int ContactStage::detect(const Data& data, const Ground& ground, const ContactSettings& s) {
  cull_.reachAll();
  recorded_count_ = collide(data, ground, s, recorded_, true);
  for (int k = 0; k < recorded_count_; ++k) {
    recorded_[k].normal_force = 0.0;
    recorded_[k].friction.setZero();
  }
  return recorded_count_;
}

int ContactStage::groundContactsByGroup(const Data& data, const Ground& g, const ContactSettings& s,
                                        std::vector<Contact>& out, bool placed, ExternalForces& fext, bool record) {
  // A group's contacts touch only its own bodies (fext entries, world shapes, cull flags), so
  // the parts share nothing; each writes from slot group_shape_[g0] (at most one contact per
  // ground shape), then the parts' runs are moved together in order.
  const int groups = static_cast<int>(group_shape_.size()) - 1;
  int parts = 0;
  forEachPart(data.workers, groups, [&](int g0, int g1, int part) {
    const int k0 = group_shape_[g0];
    const int k1 = groundContacts(data, g, out, k0, placed, record, k0, group_shape_[g1]);
    forces(data, g, s, out, k0, k1, fext, record);
    part_start_[part] = k0;
    part_count_[part] = k1 - k0;
    if (g1 == groups) parts = part + 1;  // (the last part knows the count)
  });
  int n = 0;
  for (int p = 0; p < parts; ++p) {
    const auto from = out.begin() + part_start_[p];
    if (part_start_[p] != n) std::copy(from, from + part_count_[p], out.begin() + n);
    n += part_count_[p];
  }
  return n;
}

void ContactStage::beginInSolve(const Ground& g, const ContactSettings& s, bool record) {
  in_ground_ = &g;
  in_settings_ = &s;
  in_record_ = record;
}

void ContactStage::groupForces(int grp, GroupPoses& poses) {
  // groundContacts + forces of apply for the group's ground shapes, body by body (runs_), with
  // the poses of pass 1 for kinematics(): a body whose ball (its origin, GroundCull::ownReach) is clear of
  // the ground has no contact, a shape whose ball is clear neither (at record the feet's are
  // placed all the same: footLoads reads them).
  const Ground& g = *in_ground_;
  const bool record = in_record_;
  std::vector<Contact>& out = record ? recorded_ : scratch_;
  int n = group_shape_[grp];
  for (int r = group_run_[grp]; r < group_run_[grp + 1]; ++r) {
    const BodyRun& run = runs_[r];
    const int rb = run.rbody;
    if (!(record && run.foot) && GroundCull::clear(g, poses.origin(rb), cull_.ownReach(rb))) continue;
    const WorldMotion B = poses.world(rb);
    Vec3 nB = Vec3::Zero(), fB = Vec3::Zero();  // the body's contact force, world axes, about its origin
    const int n0 = n;
    for (int i = run.s0; i < run.s1; ++i) {
      const int k = ground_shapes_[i];
      const Placed& p = placed_[k];
      const Vec3 centre = B.r + B.R * p.center;
      if (!(record && p.foot) && GroundCull::clear(g, centre, p.radius)) continue;
      WorldShape& w = world_[k];
      w.c = centre;
      if (!p.sphere) w.R.noalias() = B.R * p.axes;
      w.a = shapes_->shapes[k].semi_axes;
      const ContactGeometry c = shapeGroundContact(w, g);
      if (!(c.depth > 0.0)) continue;
      Contact& o = out[n++];
      setGroundContact(o, k, c);
      const Vec3 x = c.point - B.r;  // from the body origin
      const CompliantForce f =
          compliantContactForce(in_settings_->compliant, g.friction, c.depth, c.normal, B.u + B.w.cross(x));
      if (record) o.point_body = r_->X_body[o.body].point(B.R.transpose() * x);
      o.normal_force = f.normal;
      o.friction = f.friction;
      const Vec3 F = o.force();
      nB += x.cross(F);
      fB += F;
    }
    if (n > n0) poses.addForce(rb, nB, fB);  // (no shape of the body touched: nothing to add)
  }
  group_count_[grp] = n - group_shape_[grp];
}

void ContactStage::endInSolve() {
  if (!in_record_) return;
  int n = 0;
  for (size_t grp = 0; grp < group_count_.size(); ++grp) {
    const auto from = recorded_.begin() + group_shape_[grp];
    if (group_shape_[grp] != n) std::copy(from, from + group_count_[grp], recorded_.begin() + n);
    n += group_count_[grp];
  }
  recorded_count_ = n;
  footLoads(*in_ground_);
}

void ContactStage::apply(const Data& data, const Ground& ground, const ContactSettings& s, ExternalForces& fext,
                         bool record) {
  std::vector<Contact>& out = record ? recorded_ : scratch_;
  const bool segments = segmentsOn(s);
  int n = 0;
  if (ground.enabled) {
    if (segments) placeShapes(data);  // the broad phase boxes every segment shape
    n = groundContactsByGroup(data, ground, s, out, segments, fext, record);
    const int m = segmentContacts(s, out, n);
    forces(data, ground, s, out, n, m, fext, record);
    n = m;
  } else {
    n = collide(data, ground, s, out, record);
    forces(data, ground, s, out, 0, n, fext, record);
  }
  if (record) {
    recorded_count_ = n;
    footLoads(ground);
  }
}

}  // namespace anthrodyn
