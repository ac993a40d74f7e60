#include "core/multibody/reduce.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/spatial/array_ops.hpp"

namespace anthrodyn {

namespace {

/// One body of the intermediate "proto" tree: the full tree with partly locked
/// universal/Euler joints split into chains and locked joints turned into welds.
struct Proto {
  int parent = -1;  // proto index
  int owner = 0;    // full body it comes from
  Joint joint;
  Transform Xtree;
  Inertia I;
  std::vector<int> qidx, vidx;  // full-model q / v indices of this joint's coordinates
  std::string name, jname;
};

/// Rotation of one axis of a universal/Euler joint as a transform (child_X_previous).
Transform axisRotation(const Vec3& a, double angle) {
  return Transform(Eigen::AngleAxisd(angle, a).toRotationMatrix().transpose(), Vec3::Zero());
}

void checkArguments(const Model& full, const std::vector<char>& locked, const VecX& q) {
  if (static_cast<int>(locked.size()) != full.nv)
    throw std::invalid_argument("reduceModel: locked has " + std::to_string(locked.size()) + " entries, expected nv = " +
                                std::to_string(full.nv));
  Model::checkVector(q, full.nq, "reduceModel: q");
  for (int d = 0; d < full.nv; ++d)
    if (locked[d] && !full.dofHasCoordinate(d))
      throw std::invalid_argument("reduceModel: DOF \"" + full.dof_names[d] +
                                  "\" has no scalar coordinate and cannot be locked");
}

/// The proto tree: every full body in order, a partly locked joint split into its chain
/// (links first, then the body welded after the last free axis) when `split`.
std::vector<Proto> protoTree(const Model& full, const std::vector<char>& locked, const VecX& q, bool split,
                             std::vector<int>& protoOf, std::vector<char>& keptLocked) {
  const int N = full.nbodies();
  // One proto per body, plus at most one chain link per free axis of a split joint.
  std::size_t count = N;
  for (int i = 0; i < N && split; ++i) {
    int nl = 0;
    for (int k = 0; k < full.joints[i].nv; ++k) nl += locked[full.idx_v[i] + k] != 0;
    if (nl > 0 && nl < full.joints[i].nv) count += full.joints[i].nv - nl;
  }
  std::vector<Proto> protos;
  protos.reserve(count);
  protoOf.assign(N, -1);
  keptLocked.assign(full.nv, 0);
  for (int i = 0; i < N; ++i) {
    const Joint& J = full.joints[i];
    const int k0 = full.idx_v[i], q0 = full.idx_q[i];
    const int pp = full.parent[i] < 0 ? -1 : protoOf[full.parent[i]];
    int nl = 0;
    for (int k = 0; k < J.nv; ++k) nl += locked[k0 + k] != 0;
    Proto pr;
    pr.parent = pp;
    pr.owner = i;
    pr.I = full.inertia[i];
    pr.name = full.body_names[i];
    pr.jname = full.joint_names[i];
    if (nl == 0 || (nl < J.nv && !split)) {
      pr.joint = J;
      pr.Xtree = full.Xtree[i];
      for (int k = 0; k < J.nq; ++k) pr.qidx.push_back(q0 + k);
      for (int k = 0; k < J.nv; ++k) {
        pr.vidx.push_back(k0 + k);
        if (locked[k0 + k]) keptLocked[k0 + k] = 1;
      }
    } else if (nl == J.nv) {  // whole joint locked: a weld at the locked configuration
      pr.joint = Joint::fixed();
      pr.Xtree = J.transform(q.data() + q0) * full.Xtree[i];
    } else {  // partly locked universal/Euler joint: chain of the free axes
      Transform pending = full.Xtree[i];
      int parent = pp, link = 0;
      for (int k = 0; k < J.nv;) {
        if (locked[k0 + k]) {
          pending = axisRotation(J.axes[k], q[q0 + k]) * pending;
          ++k;
          continue;
        }
        const bool pair = k + 1 < J.nv && !locked[k0 + k + 1];
        Proto c;
        c.parent = parent;
        c.owner = i;
        c.joint = pair ? Joint::universal(J.axes[k], J.axes[k + 1]) : Joint::revolute(J.axes[k]);
        c.Xtree = pending;
        c.name = full.body_names[i] + "#" + std::to_string(link);
        c.jname = full.joint_names[i] + "#" + std::to_string(link);
        for (int j = 0; j < (pair ? 2 : 1); ++j) {
          c.qidx.push_back(q0 + k + j);
          c.vidx.push_back(k0 + k + j);
        }
        protos.push_back(std::move(c));
        parent = static_cast<int>(protos.size()) - 1;
        pending = Transform();
        ++link;
        k += pair ? 2 : 1;
      }
      pr.parent = parent;
      pr.joint = Joint::fixed();  // the body itself, welded after the last free axis
      pr.Xtree = pending;
    }
    protos.push_back(std::move(pr));
    protoOf[i] = static_cast<int>(protos.size()) - 1;
  }
  return protos;
}

}  // namespace

ReducedModel reduceModel(const Model& full, const std::vector<char>& locked, const VecX& q,
                         bool split_partial_joints) {
  checkArguments(full, locked, q);
  const int N = full.nbodies();
  std::vector<int> protoOf;
  std::vector<char> keptLockedFull;
  std::vector<Proto> protos = protoTree(full, locked, q, split_partial_joints, protoOf, keptLockedFull);
  // Fold welds into their parents: rb[p] is the reduced body carrying proto p, Xr[p]
  // = proto_X_reducedbody.
  const int P = static_cast<int>(protos.size());
  std::vector<int> rb(P, -1);
  std::vector<Transform> Xr(P);
  std::vector<Proto> rbodies;
  rbodies.reserve(P);
  for (int p = 0; p < P; ++p) {
    Proto& pr = protos[p];
    if (pr.joint.type == JointType::Fixed && pr.parent >= 0) {
      rb[p] = rb[pr.parent];
      Xr[p] = pr.Xtree * Xr[pr.parent];
      Proto& host = rbodies[rb[p]];
      host.I = host.I + pr.I.transformedToParent(Xr[p]);
    } else {
      const int parent = pr.parent;
      Proto r = std::move(pr);  // (protos[p] is not read again)
      r.parent = parent < 0 ? -1 : rb[parent];
      if (parent >= 0) r.Xtree = r.Xtree * Xr[parent];
      rbodies.push_back(std::move(r));
      rb[p] = static_cast<int>(rbodies.size()) - 1;
      Xr[p] = Transform();
    }
  }
  // The reduced bodies of one group of whole trees of the full model are contiguous and
  // form whole trees: one small model per group through addBody (linear name checks on a
  // few bodies), joined by Model::concatenate (one sort of the names).
  ReducedModel r;
  const std::vector<int> groups = treeGroups(full);
  std::vector<Model> parts(groups.size() - 1);
  const int R = static_cast<int>(rbodies.size());
  std::vector<std::string> dofs;  // one body's DOF names (capacity reused)
  int b = 0;
  for (std::size_t g = 0; g + 1 < groups.size(); ++g) {
    Model& part = parts[g];
    part.gravity = full.gravity;
    const int first = b;
    for (; b < R && rbodies[b].owner < groups[g + 1]; ++b) {
      const Proto& x = rbodies[b];
      dofs.resize(x.vidx.size());
      for (std::size_t k = 0; k < x.vidx.size(); ++k) dofs[k] = full.dof_names[x.vidx[k]];
      part.addBody(x.parent < 0 ? -1 : x.parent - first, x.joint, x.Xtree, x.I, x.name, x.jname, dofs);
      for (std::size_t k = 0; k < x.vidx.size(); ++k) {
        const int d = x.vidx[k];
        if (full.dofHasCoordinate(d)) part.setLimits(part.nv - x.joint.nv + static_cast<int>(k), full.lower[d], full.upper[d]);
      }
      r.qmap.insert(r.qmap.end(), x.qidx.begin(), x.qidx.end());
      r.vmap.insert(r.vmap.end(), x.vidx.begin(), x.vidx.end());
    }
  }
  r.model = Model::concatenate(std::move(parts));
  r.model.gravity = full.gravity;
  r.body.assign(N, 0);
  r.X_body.assign(N, Transform());
  for (int i = 0; i < N; ++i) {
    r.body[i] = rb[protoOf[i]];
    r.X_body[i] = Xr[protoOf[i]];
  }
  r.kept_locked.assign(r.model.nv, 0);
  r.coordinate.assign(r.model.nv, -1);
  for (int k = 0; k < r.model.nv; ++k) {
    r.kept_locked[k] = keptLockedFull[r.vmap[k]];
    r.coordinate[k] = r.model.qIndexOfDof(k);
  }
  r.identity = r.model.nq == full.nq && r.model.nv == full.nv;
  for (int k = 0; r.identity && k < r.model.nq; ++k) r.identity = r.qmap[k] == k;
  for (int k = 0; r.identity && k < r.model.nv; ++k) r.identity = r.vmap[k] == k;
  return r;
}

void gatherState(const ReducedModel& r, const VecX& q, const VecX& v, VecX& qr, VecX& vr) {
  if (r.identity) {  // the same entries, without the index loads (a few % of a step of many humans)
    copyDoubles(q.data(), r.model.nq, qr.data());
    copyDoubles(v.data(), r.model.nv, vr.data());
    return;
  }
  for (int k = 0; k < r.model.nq; ++k) qr[k] = q[r.qmap[k]];
  for (int k = 0; k < r.model.nv; ++k) vr[k] = v[r.vmap[k]];
}

void scatterState(const ReducedModel& r, const VecX& qr, const VecX& vr, VecX& q, VecX& v) {
  if (r.identity) {
    copyDoubles(qr.data(), r.model.nq, q.data());
    copyDoubles(vr.data(), r.model.nv, v.data());
    return;
  }
  for (int k = 0; k < r.model.nq; ++k) q[r.qmap[k]] = qr[k];
  for (int k = 0; k < r.model.nv; ++k) v[r.vmap[k]] = vr[k];
}

void pointForcesOnReducedBodies(const ReducedModel& r, const std::vector<PointForce>& forces,
                                const std::vector<Transform>& X0, ExternalForces& out) {
  for (auto& f : out) f.setZero();
  for (const PointForce& e : forces) {
    const int b = r.body[e.body];
    const Vec3 p = r.X_body[e.body].pointInverse(e.point_body);  // the point in the reduced body
    out[b] += pointForceOnBody(X0[b], p, e.force_world);
  }
}

}  // namespace anthrodyn
