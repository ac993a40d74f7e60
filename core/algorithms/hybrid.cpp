#include "core/algorithms/hybrid.hpp"

#include <limits>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/aba_steps.hpp"
#include "core/multibody/dispatch.hpp"

namespace anthrodyn {

namespace {
/// ws.tau of a prescribed DOF whose force was not asked for (hybridDynamics, torques = false).
const double kNotComputed = std::numeric_limits<double>::quiet_NaN();

/// S_k^T f, column k of B.S (an angular S has zero rows 3..5: s_k . n).
inline double sDotForce(const ArticulatedBody& B, int k, const Force& f) {
  if (B.angular) return Eigen::Map<const Vec3>(B.S + 6 * k).dot(f.head<3>());
  return Eigen::Map<const Motion>(B.S + 6 * k).dot(f);
}
}  // namespace

HybridWorkspace::HybridWorkspace(const Model& model) : qdd(VecX::Zero(model.nv)), tau(VecX::Zero(model.nv)) {}

void hybridDynamics(const Model& model, Data& data, HybridWorkspace& ws, const VecX& q, const VecX& v,
                    const VecX& tau, const VecX& qdd_des, const std::vector<char>& prescribed,
                    const ExternalForces* fext, bool torques, GroupForceSource* source) {
  hybridDynamics(model, data, ws, q, v, tau, qdd_des, prescribed, fext, gravityOffset(model), torques, source);
}

namespace detail {

void hybridFactorGroup(const Model& model, Data& data, int b, int e, const VecX& q, const VecX& v, const VecX& tau,
                       const VecX& qdd_des, const std::vector<char>& prescribed, const ExternalForces* fext,
                       const Motion& a0, int part, GroupForceSource* source, int g) {
  ArticulatedBody* W = data.scratchOf(part);
  auto parentOf = [&](int i) -> ArticulatedBody* {
    const int p = model.parent[i];
    return p < 0 ? nullptr : W + (p - b);
  };
  // Which subtrees move rigidly with their parent (B.rigid: every DOF in them prescribed):
  // a body's own DOFs, then leaves to root, a body that is not rigid makes its parent not.
  for (int i = b; i < e; ++i) {
    const int nvi = model.joints[i].nv, k0 = model.idx_v[i];
    bool all = true;
    for (int k = 0; k < nvi; ++k) all = all && prescribed[k0 + k];
    W[i - b].rigid = all;
  }
  for (int i = e - 1; i > b; --i)
    if (!W[i - b].rigid && model.parent[i] >= b) W[model.parent[i] - b].rigid = false;
  // Pass 1 (root to leaves): kinematics and bias forces as in aba, and the prescribed
  // accelerations folded into the velocity-product term, c'_i = c_i + S_P qdd_P (RBDA
  // sec. 9.2). S's columns are reordered: force DOFs first (B.n of them), then the
  // prescribed ones; B.col maps them back to the joint's columns.
  for (int i = b; i < e; ++i) {
    ArticulatedBody& B = W[i - b];
    const ArticulatedBody* P = parentOf(i);
    detail::velocityStep(model, data.joint_code[i], B, P, i, q, v, a0);
    const int nvi = model.joints[i].nv, k0 = model.idx_v[i];
    int nf = 0;
    for (int k = 0; k < nvi; ++k) nf += !prescribed[k0 + k];
    for (int k = 0, f = 0, p = nf; k < nvi; ++k) {
      if (prescribed[k0 + k]) {  // c' = c + S_P qdd_P (an angular S: rows 3..5 are zero)
        if (B.angular)
          B.c.head<3>().noalias() += Eigen::Map<const Vec3>(B.S + 6 * k) * qdd_des[k0 + k];
        else
          B.c.noalias() += Eigen::Map<const Motion>(B.S + 6 * k) * qdd_des[k0 + k];
        B.col[p++] = k;
      } else {
        B.col[f++] = k;
      }
    }
    if (nf > 0 && nf < nvi) {  // force columns first, then the prescribed ones
      double S[36];
      for (int k = 0; k < nvi; ++k) Eigen::Map<Motion>(S + 6 * k) = Eigen::Map<const Motion>(B.S + 6 * B.col[k]);
      for (int k = 0; k < nvi; ++k) Eigen::Map<Motion>(B.S + 6 * k) = Eigen::Map<const Motion>(S + 6 * k);
    }
    B.n = nf;
  }
  if (fext) detail::externalForceStep(model, W, b, e, *fext);
  if (source) addGroupForces(model, W, b, e, *source, g);  // the state's own forces (group_forces.hpp)
  // Pass 2 (leaves to root): articulated inertias with only the force DOFs projected out.
  for (int i = e - 1; i >= b; --i) {
    ArticulatedBody& B = W[i - b];
    ArticulatedBody* P = parentOf(i);
    const int k0 = model.idx_v[i];
    if (B.rigid) {  // the whole subtree prescribed: its composite rigid-body inertia rides on the parent
      if (P) detail::rigidCompositeToParent(B, *P);
      continue;
    }
    if (B.n == 0) {  // every DOF prescribed (or a weld), not all below: the whole IA rides on the parent
      if (P) detail::rigidToParent(B, *P);
      continue;
    }
    if (!P && B.n == 6 && model.joints[i].type == JointType::Free) {  // (columns in order: none prescribed)
      detail::backwardStepFreeRoot(B, tau.data() + k0);
      continue;
    }
    if (B.ball && B.n == 3) {  // (columns in order: none prescribed)
      detail::ballBackwardStep(B, P, tau.data() + k0);
      continue;
    }
    double tauF[6];
    for (int k = 0; k < B.n; ++k) tauF[k] = tau[k0 + B.col[k]];
    withJointSize<1, 2, 3, 4, 5, 6>(B.n, [&](auto N) { detail::backwardStep<decltype(N)::value>(B, P, tauF); });
  }
}

}  // namespace detail

void hybridDynamics(const Model& model, Data& data, HybridWorkspace& ws, const VecX& q, const VecX& v,
                    const VecX& tau, const VecX& qdd_des, const std::vector<char>& prescribed,
                    const ExternalForces* fext, const Motion& a0, bool torques, GroupForceSource* source) {
  // One group of whole trees at a time through all passes, in each tree's reference frame,
  // per-body state in its thread's scratch (entry i - b for body i), as in aba().
  const int groups = static_cast<int>(data.groups.size()) - 1;
  copyDoubles(qdd_des.data(), model.nv, ws.qdd.data());  // the prescribed DOFs'; pass 3 writes the force DOFs'
  forEachPart(data.workers, groups, [&](int g0, int g1, int part) {
    for (int g = g0; g < g1; ++g) {
      const int b = data.groups[g], e = data.groups[g + 1];
      ArticulatedBody* W = data.scratchOf(part);
      // A group with nothing prescribed is aba's: its passes, without the hybrid bookkeeping
      // (column order, rigid subtrees), and its applied forces are its tau.
      const int v0 = model.idx_v[b], v1 = e < model.nbodies() ? model.idx_v[e] : model.nv;
      char any = 0;
      for (int k = v0; k < v1; ++k) any |= prescribed[k];
      if (!any) {
        detail::abaFactorGroup(model, data, b, e, q, v, tau, fext, a0, part, source, g);
        detail::abaAccelerationGroup(model, W, b, e, ws.qdd.data());
        copyDoubles(tau.data() + v0, v1 - v0, ws.tau.data() + v0);
        continue;
      }
      auto parentOf = [&](int i) -> ArticulatedBody* {
        const int p = model.parent[i];
        return p < 0 ? nullptr : W + (p - b);
      };
      detail::hybridFactorGroup(model, data, b, e, q, v, tau, qdd_des, prescribed, fext, a0, part, source,
                                g);  // passes 1, 2
      // Pass 3 (root to leaves): accelerations of the force DOFs; then the force across a
      // joint with prescribed DOFs, f_i = IA_i a_i + pA_i, gives tau_P = S_P^T f_i.
      for (int i = b; i < e; ++i) {
        ArticulatedBody& B = W[i - b];
        const ArticulatedBody* P = parentOf(i);
        const int nvi = model.joints[i].nv, k0 = model.idx_v[i];
        if (B.rigid) {  // every DOF prescribed here and below: only tau_P = S_P^T (Ic a + pA) to find
          if (!torques) {  // nothing below needs this body's acceleration
            for (int k = 0; k < nvi; ++k) ws.tau[k0 + k] = kNotComputed;
            continue;
          }
          detail::startAcceleration(B, P);
          const Force f = detail::inertiaTimes(B.Ic, B.a) + B.pA;
          for (int k = 0; k < nvi; ++k) ws.tau[k0 + B.col[k]] = sDotForce(B, k, f);
          continue;
        }
        detail::startAcceleration(B, P);  // a' = X a_p + c' (a root: a0 in its frame + c')
        if (!P && B.n == 6 && model.joints[i].type == JointType::Free) {
          detail::forwardStepFreeRoot(B, ws.qdd.data() + k0);
        } else if (B.ball && B.n == 3) {
          detail::ballForwardStep(B, ws.qdd.data() + k0);
        } else if (B.n > 0) {
          double qF[6];
          withJointSize<1, 2, 3, 4, 5, 6>(B.n, [&](auto N) { detail::forwardStep<decltype(N)::value>(B, qF); });
          for (int k = 0; k < B.n; ++k) ws.qdd[k0 + B.col[k]] = qF[k];
        }
        for (int k = 0; k < B.n; ++k) ws.tau[k0 + B.col[k]] = tau[k0 + B.col[k]];
        if (B.n < nvi) {
          Force f;
          kernels::inertiaApply(B.IA.data(), B.a.data(), B.pA.data(), f.data());  // f_i = IA_i a_i + pA_i
          for (int k = B.n; k < nvi; ++k) ws.tau[k0 + B.col[k]] = sDotForce(B, k, f);
        }
      }
    }
  });
}

}  // namespace anthrodyn
