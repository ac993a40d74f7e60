#include "core/algorithms/aba.hpp"

#include "core/algorithms/aba_steps.hpp"
#include "core/multibody/dispatch.hpp"

namespace anthrodyn {

namespace detail {

void abaFactorGroup(const Model& model, Data& data, int b, int e, const VecX& q, const VecX& v, const VecX& tau,
                    const ExternalForces* fext, const Motion& a0, int part, GroupForceSource* source, int g) {
  ArticulatedBody* W = data.scratchOf(part);  // W[i - b]: body i
  auto parentOf = [&](int i) -> ArticulatedBody* {
    const int p = model.parent[i];
    return p < 0 ? nullptr : W + (p - b);
  };
  // Pass 1 (root to leaves): poses, S, velocities, velocity-product accelerations, IA = I, pA.
  for (int i = b; i < e; ++i) {
    W[i - b].rigid = false;  // (the scratch may hold hybridDynamics' flags)
    velocityStep(model, data.joint_code[i], W[i - b], parentOf(i), i, q, v, a0);
  }
  if (fext) externalForceStep(model, W, b, e, *fext);
  if (source) addGroupForces(model, W, b, e, *source, g);  // the state's own forces (group_forces.hpp)
  // Pass 2 (leaves to root): articulated-body inertias IA and bias forces pA.
  for (int i = e - 1; i >= b; --i) {
    ArticulatedBody* P = parentOf(i);
    const int nv = model.joints[i].nv;
    const double* taui = tau.data() + model.idx_v[i];
    if (nv == 0) {
      if (P) rigidToParent(W[i - b], *P);  // welded body: its whole inertia rides on the parent
    } else if (!P && model.joints[i].type == JointType::Free) {
      backwardStepFreeRoot(W[i - b], taui);
    } else if (W[i - b].ball) {
      ballBackwardStep(W[i - b], P, taui);
    } else {
      withJointSize<1, 2, 3, 6>(nv, [&](auto N) { backwardStep<decltype(N)::value>(W[i - b], P, taui); });
    }
  }
}

void abaAccelerationGroup(const Model& model, ArticulatedBody* W, int b, int e, double* qdd) {
  // Pass 3 (root to leaves): accelerations. A root's a' = a0 + c (a0 in its frame, from pass 1).
  for (int i = b; i < e; ++i) {
    const int p = model.parent[i];
    const ArticulatedBody* P = p < 0 ? nullptr : W + (p - b);
    ArticulatedBody& B = W[i - b];
    startAcceleration(B, P);  // a' = X a_p + c_i
    const int nv = model.joints[i].nv;
    double* qddi = qdd + model.idx_v[i];
    if (nv == 0) continue;
    if (!P && model.joints[i].type == JointType::Free)
      forwardStepFreeRoot(B, qddi);
    else if (B.ball)
      ballForwardStep(B, qddi);
    else
      withJointSize<1, 2, 3, 6>(nv, [&](auto N) { forwardStep<decltype(N)::value>(B, qddi); });
  }
}

}  // namespace detail

const VecX& aba(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& tau,
                const ExternalForces* fext) {
  const Motion a0 = gravityOffset(model);
  // Each group of whole trees (one human of a scene) through all three passes before the
  // next, its per-body state in its thread's scratch (entry i - b for body i); with
  // data.workers the groups are split into one contiguous range per thread.
  const int groups = static_cast<int>(data.groups.size()) - 1;
  forEachPart(data.workers, groups, [&](int g0, int g1, int part) {
    for (int g = g0; g < g1; ++g) {
      const int b = data.groups[g], e = data.groups[g + 1];
      detail::abaFactorGroup(model, data, b, e, q, v, tau, fext, a0, part);            // passes 1 and 2
      detail::abaAccelerationGroup(model, data.scratchOf(part), b, e, data.qdd.data());  // pass 3
    }
  });
  return data.qdd;
}

}  // namespace anthrodyn
