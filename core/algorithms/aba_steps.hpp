// The per-body steps of the articulated-body recursions, shared by aba.cpp and hybrid.cpp:
// RBDA Table 7.1 with every body's quantities in its tree-aligned frame (the tree root's axes,
// the body's origin; aba.hpp says why). Per-body state lives in Data::scratch
// (ArticulatedBody), one group of trees at a time. Internal header: not part of the public API.
#pragma once

#include <algorithm>

#include "core/algorithms/aba_kernels.hpp"
#include "core/multibody/data.hpp"
#include "core/multibody/forces.hpp"
#include "core/multibody/joint.hpp"
#include "core/spatial/array_ops.hpp"
#include "core/spatial/cholesky.hpp"

namespace anthrodyn::detail {

using kernels::Mat6N;
using kernels::MatNN;
using kernels::VecN;

/// A motion or force vector in coordinates with axes R (columns, in the root's axes),
/// re-expressed in the root's axes about the same point: [R m_ang; R m_lin].
EIGEN_ALWAYS_INLINE Vec6 rotated(const Mat3& R, const Vec6& m) { return spatial(R * m.head<3>(), R * m.tail<3>()); }

/// A motion vector about a point moved by d (same axes): [w; v + w x d] (RBDA eq. 2.24, E = 1).
EIGEN_ALWAYS_INLINE Motion shiftedMotion(const Motion& m, const Vec3& d) {
  const Vec3 w = m.head<3>();
  return spatial(w, m.tail<3>() + w.cross(d));
}

/// a x b on 3-vectors, plain scalar code (Eigen's SSE cross product spends more on shuffles
/// than on the six products, callgrind).
EIGEN_ALWAYS_INLINE Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}
/// M v for a column-major 3 x 3 M, plain scalar code.
EIGEN_ALWAYS_INLINE Vec3 mul(const Mat3& M, const Vec3& v) {
  const double* m = M.data();
  return Vec3(m[0] * v[0] + m[3] * v[1] + m[6] * v[2], m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
              m[2] * v[0] + m[5] * v[1] + m[8] * v[2]);
}

/// I v of a rigid-body inertia (Inertia::apply: [Ibar w + h x u; m u - h x w]) in plain
/// scalar code (mul, cross): the rigid subtrees of hybrid dynamics ran ~2.5 % faster with it in
/// the module (docs/benchmarks.md, "Ninth round").
EIGEN_ALWAYS_INLINE Force inertiaTimes(const Inertia& I, const Motion& v) {
  const Vec3 w = v.head<3>(), u = v.tail<3>();
  return spatial(mul(I.Ibar, w) + cross(I.h, u), I.m * u - cross(I.h, w));
}

/// The rigid-body inertia I (body coordinates, about the body origin) in the body's
/// tree-aligned frame, axes R: the same point, rotated axes (RBDA eq. 2.66 with r = 0),
/// Ibar' = R Ibar R^T into Ib and h' = R h into h (m is unchanged). principal
/// (ArticulatedJointCode): Ibar = diag(l) and h = (0, 0, h_z), as for a segment in its
/// principal axes with its centre of mass on the long axis, so R Ibar = R diag(l) (9
/// products, not 27) and h' = h_z R e_z (3, not 9); the same sums without their zero terms.
EIGEN_ALWAYS_INLINE void alignedInertia(const Inertia& I, bool principal, const Mat3& Rm, Mat3& Ib, Vec3& h) {
  const Mat3 R = Rm;
  Mat3 T;  // R Ibar
  if (principal) {
    h = I.h.z() * R.col(2);
    for (int j = 0; j < 3; ++j) T.col(j) = I.Ibar(j, j) * R.col(j);
  } else {
    const Mat3 Ibar = I.Ibar;
    h = mul(R, I.h);
    for (int j = 0; j < 3; ++j) T.col(j) = mul(R, Ibar.col(j));
  }
  for (int j = 0; j < 3; ++j)
    for (int k = j; k < 3; ++k)  // T R^T, symmetric: upper triangle, mirrored
      Ib(j, k) = Ib(k, j) = T(j, 0) * R(k, 0) + T(j, 1) * R(k, 1) + T(j, 2) * R(k, 2);
}

/// The 6 x 6 matrix [Ib  [h]x; [h]x^T  m 1] of a rigid-body inertia (RBDA eq. 2.63) into IA.
EIGEN_ALWAYS_INLINE void inertiaMatrix(double m, const Mat3& Ib, const Vec3& h, Mat6& IA) {
  double* a = IA.data();
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) a[6 * k + j] = Ib(j, k);
  const double hx = h.x(), hy = h.y(), hz = h.z();
  // [h]x (rows 0..2, columns 3..5) and its transpose (rows 3..5, columns 0..2)
  a[18] = 0.0, a[19] = hz, a[20] = -hy;
  a[24] = -hz, a[25] = 0.0, a[26] = hx;
  a[30] = hy, a[31] = -hx, a[32] = 0.0;
  a[3] = 0.0, a[4] = -hz, a[5] = hy;
  a[9] = hz, a[10] = 0.0, a[11] = -hx;
  a[15] = -hy, a[16] = hx, a[17] = 0.0;
  a[21] = m, a[22] = 0.0, a[23] = 0.0;
  a[27] = 0.0, a[28] = m, a[29] = 0.0;
  a[33] = 0.0, a[34] = 0.0, a[35] = m;
}

/// IA = the rigid-body inertia I in the body's tree-aligned frame (alignedInertia, then
/// inertiaMatrix); also returns Ibar' and h'. Always inlined: out of line (GCC's choice for
/// this size), each of the 15 calls made pass 1 spill and reload its live vector registers, all
/// caller-saved in the x86-64 ABI (callgrind).
EIGEN_ALWAYS_INLINE void inertiaToAligned(const Inertia& I, bool principal, const Mat3& R, Mat6& IA, Mat3& Ib,
                                          Vec3& h) {
  // Locals first, stores last: IA may alias nothing, but the compiler cannot know that.
  Mat3 Ibl;
  Vec3 hl;
  alignedInertia(I, principal, R, Ibl, hl);
  inertiaMatrix(I.m, Ibl, hl, IA);
  Ib = Ibl;
  h = hl;
}

/// velocityStep for any other joint (and a tree root): Joint::calc in body coordinates,
/// rotated to the root's axes. Out of line: the human has one such body (its free root), and
/// inlined it costs the rotational path registers and a larger frame (callgrind).
__attribute__((noinline)) inline void generalVelocityStep(const Joint& J, const Transform& Xt, const Inertia& I,
                                                          const ArticulatedJointCode& code, ArticulatedBody& B,
                                                          const ArticulatedBody* P, const double* qi, const double* qdi,
                                                          const Motion& a0) {
  const int n = J.nv;
  Transform Xj;
  MatS S;
  Motion cJ, vJ;
  J.calc(qi, qdi, Xj, S, cJ, vJ);
  if (!P) {  // a root: its own body frame
    B.R.setIdentity();
    B.d.setZero();
    copyDoubles(S.data(), 6 * n, B.S);  // (std::copy: a call to memmove in WebAssembly)
    B.v = vJ;
    B.c = cJ;  // + v x vJ = vJ x vJ = 0
    const Transform Xup = code.tree_rotation ? Xj * Xt : Transform(Xj.E, Xt.r + Xj.r);
    B.a = Xup.apply(a0);  // world -> root body
    B.X0 = Xup;           // (GroupPoses: the tree's place in the world)
    B.IA = I.matrix();
    if (B.rigid) B.Ic = I;
  } else {
    // Xup = Xj Xtree = (E, r): body axes in the parent E^T, body origin r in parent coordinates.
    const Mat3 E = code.tree_rotation ? Mat3(Xj.E * Xt.E) : Xj.E;
    const Vec3 r = code.tree_rotation ? Vec3(Xt.r + Xt.E.transpose() * Xj.r) : Vec3(Xt.r + Xj.r);
    B.d = P->R * r;
    B.R = P->R * E.transpose();
    for (int k = 0; k < n; ++k) Eigen::Map<Motion>(B.S + 6 * k) = rotated(B.R, S.col(k));
    const Motion vJR = rotated(B.R, vJ);
    const Motion vp = shiftedMotion(P->v, B.d);
    B.v = vp + vJR;
    B.c = rotated(B.R, cJ) + crossMotion(vp, vJR);
    Mat3 Ib;
    Vec3 h;
    inertiaToAligned(I, code.principal, B.R, B.IA, Ib, h);
    if (B.rigid) B.Ic.m = I.m, B.Ic.h = h, B.Ic.Ibar = Ib;
  }
  B.pA = crossForce(B.v, B.IA * B.v);  // pA = v x* I v (- f_ext: externalForceStep)
}

/// Pass 1 for body i (RBDA Table 7.1, first loop) in its tree-aligned frame; B is its scratch
/// entry, P its parent's (nullptr for a tree root), code its Data::joint_code. Fills B.R, B.d
/// (pose), B.S (6 x nv), B.n, B.angular, B.ball, B.v = v_p (moved to this origin) + S qd,
/// B.c = c_J + v x vJ, B.IA = I_i (B.rigid, set by the caller: B.Ic = I_i instead) and
/// B.pA = v x* I v (externalForceStep subtracts f_ext). A root's frame is its own body frame
/// (R = 1; S, v, c as the joint gives them), and B.a = the gravity offset a0 in it (pass 3
/// starts from it).
///   Revolute, universal, Euler joints: the axes come out of the rotation chain that gives
///   the pose (Joint::rotateAxes), S_k = [s_k; 0], c_J = sum_{k<l} qd_k qd_l s_k x s_l.
///   Other joints: Joint::calc in body coordinates, rotated to the root's axes.
inline void velocityStep(const Model& model, const ArticulatedJointCode& code, ArticulatedBody& B,
                         const ArticulatedBody* P, int i, const VecX& q, const VecX& v, const Motion& a0) {
  // (B.rigid is the caller's: hybridFactorGroup's, false in aba)
  const Joint& J = model.joints[i];
  const Transform& Xt = model.Xtree[i];
  const Inertia& I = model.inertia[i];
  const double* qi = q.data() + model.idx_q[i];
  const double* qdi = v.data() + model.idx_v[i];
  const int n = J.nv;
  B.n = n;
  B.angular = code.rotational || J.type == JointType::Spherical;
  B.ball = B.angular && n == 3;
  if (P && code.rotational) {
    if (code.tree_rotation)
      B.R.noalias() = P->R * Xt.E.transpose();  // the joint frame's axes, rotated below
    else
      B.R = P->R;
    B.d = mul(P->R, Xt.r);
    Vec3 s[3];
    J.rotateAxes(qi, B.R, s, code.axis);
    Vec3 w = qdi[0] * s[0], cw = Vec3::Zero();  // vJ = [w; 0]
    for (int k = 1; k < n; ++k) w += qdi[k] * s[k];
    for (int k = 0; k + 1 < n; ++k)
      for (int l = k + 1; l < n; ++l) cw += (qdi[k] * qdi[l]) * cross(s[k], s[l]);
    for (int k = 0; k < n; ++k) {
      double* Sk = B.S + 6 * k;
      Sk[0] = s[k].x();
      Sk[1] = s[k].y();
      Sk[2] = s[k].z();
      Sk[3] = Sk[4] = Sk[5] = 0.0;
    }
    const Vec3 wp = P->v.head<3>();
    const Vec3 vl = P->v.tail<3>() + cross(wp, B.d);  // the parent's velocity at this origin
    const Vec3 wi = wp + w;
    B.v.head<3>() = wi;
    B.v.tail<3>() = vl;
    B.c.head<3>() = cw + cross(wp, w);  // c = c_J + v_p x vJ
    B.c.tail<3>() = cross(vl, w);
    Mat3 Ib;
    Vec3 h;
    if (B.rigid) {  // the ten numbers only (rigidCompositeToParent)
      alignedInertia(I, code.principal, B.R, Ib, h);
      B.Ic.m = I.m, B.Ic.h = h, B.Ic.Ibar = Ib;
    } else {
      inertiaToAligned(I, code.principal, B.R, B.IA, Ib, h);
    }
    const Vec3 nI = mul(Ib, wi) + cross(h, vl), fI = I.m * vl - cross(h, wi);  // I v
    B.pA.head<3>() = cross(wi, nI) + cross(vl, fI);                             // v x* I v
    B.pA.tail<3>() = cross(wi, fI);
    return;
  }
  generalVelocityStep(J, Xt, I, code, B, P, qi, qdi, a0);
}

/// The rest of pass 1's pA = v x* I v - f_ext (RBDA Table 7.1) for the bodies [b, e) of a group
/// (W[i - b]: body i, after velocityStep): each body's f_ext (body coordinates) in its aligned
/// frame. Bodies whose force is exactly zero are skipped (most bodies of a scene with contacts:
/// the rotation is ~50 instructions a body; a NaN is not zero, so it propagates).
inline void externalForceStep(const Model& model, ArticulatedBody* W, int b, int e, const ExternalForces& fext) {
  for (int i = b; i < e; ++i) {
    const Force& f = fext[i];
    if (f[0] == 0.0 && f[1] == 0.0 && f[2] == 0.0 && f[3] == 0.0 && f[4] == 0.0 && f[5] == 0.0) continue;
    ArticulatedBody& B = W[i - b];
    if (model.parent[i] >= 0)
      B.pA -= rotated(B.R, f);
    else
      B.pA -= f;  // a root: its own body frame
  }
}

/// D^-1 of the symmetric positive-definite joint-space inertia D = S^T IA S: Eigen's
/// closed-form cofactor inverse up to 4 x 4; Cholesky (spatial/cholesky.hpp) beyond --
/// Eigen's fixed 5x5/6x6 inverse goes through partial-pivot LU, ~4x the work.
template <int N>
EIGEN_ALWAYS_INLINE void invertD(const double* D, double* Dinv) {
  if constexpr (N <= 4) {
    Eigen::Map<MatNN<N>> out(Dinv);
    out = Eigen::Map<const MatNN<N>>(D).inverse();
  } else {
    spdInverse<N>(D, Dinv);
  }
}

/// Pass 2 for body B (RBDA Table 7.1, second loop) with N DOFs projected out (the first N
/// columns of B.S) and generalized forces tauF: U = IA S, D = S^T U, u = tau - S^T pA; then,
/// unless B is a root, Ia = IA - U D^-1 U^T and pa = pA + Ia c + U D^-1 u go to the parent,
/// IA_p += X^T Ia X and pA_p += X^T pa with X the translation between the two origins
/// (kernels::shiftToParent; the axes are the same, so no rotation).
template <int N, bool Angular>
EIGEN_ALWAYS_INLINE void backwardStepImpl(ArticulatedBody& B, ArticulatedBody* P, const double* tauF) {
  double D[N * N];
  kernels::projectInertia<N, Angular>(B.IA.data(), B.S, B.U, D);
  invertD<N>(D, B.Dinv);
  const Eigen::Map<const Mat6N<N>> S(B.S);
  Eigen::Map<VecN<N>> u(B.u);
  u = Eigen::Map<const VecN<N>>(tauF);
  if constexpr (Angular)
    u.noalias() -= S.template topRows<3>().transpose() * B.pA.head<3>();
  else
    u.noalias() -= S.transpose() * B.pA;
  if (!P) return;
  alignas(16) double Ia[36], pa[6];
  kernels::articulatedInertia<N>(B.IA.data(), B.pA.data(), B.U, B.Dinv, B.u, B.c.data(), Ia, pa);
  kernels::shiftToParent(Ia, pa, B.d, P->IA.data(), P->pA.data());
}
template <int N>
EIGEN_ALWAYS_INLINE void backwardStep(ArticulatedBody& B, ArticulatedBody* P, const double* tauF) {
  if (B.angular)
    backwardStepImpl<N, true>(B, P, tauF);
  else
    backwardStepImpl<N, false>(B, P, tauF);
}

/// Pass 2 for a joint whose S = [s; 0] spans every rotation (B.ball: an Euler or spherical
/// joint with all three DOFs free, s 3 x 3 invertible). The projection of Table 7.1 has a
/// closed form here: with IA = [A B; B^T C] about the body origin, D = s^T A s and
///     U D^-1 U^T = [A s; B^T s] (s^T A s)^-1 [s^T A  s^T B] = [A  B; B^T  B^T A^-1 B],
/// so Ia = IA - U D^-1 U^T = [0 0; 0 L], L = C - B^T W, W = A^-1 B: a ball joint passes no
/// moment on to its parent, only force. With u = tau - s^T n (pA = [n; f]) and
/// t = s^-T u = s^-T tau - n, U D^-1 u = [t; W^T t], so pa = pA + Ia c + U D^-1 u =
/// [s^-T tau; f + L c_lin + W^T t]. Keeps A^-1 (in Dinv), W and s^-1 (in U) and t (in u) for
/// pass 3 (ballForwardStep).
EIGEN_ALWAYS_INLINE void ballBackwardStep(ArticulatedBody& B, ArticulatedBody* P, const double* tau) {
  Mat3 Ainv;
  symmetricInverse3(B.IA.data(), 6, Ainv.data());
  const Mat3 W = Ainv * B.IA.topRightCorner<3, 3>();
  // s^-1 by cofactors: rows (s1 x s2, s2 x s0, s0 x s1) / det s.
  const Eigen::Map<const Vec3> s0(B.S), s1(B.S + 6), s2(B.S + 12);
  const Vec3 c0 = s1.cross(s2), c1 = s2.cross(s0), c2 = s0.cross(s1);
  const double idet = 1.0 / s0.dot(c0);
  Mat3 sinv;
  sinv.row(0) = idet * c0;
  sinv.row(1) = idet * c1;
  sinv.row(2) = idet * c2;
  const Vec3 tq = sinv.transpose() * Eigen::Map<const Vec3>(tau);  // s^-T tau
  const Vec3 t = tq - B.pA.head<3>();
  Eigen::Map<Mat3>(B.Dinv) = Ainv;
  Eigen::Map<Mat3>(B.U) = W;
  Eigen::Map<Mat3>(B.U + 9) = sinv;
  Eigen::Map<Vec3>(B.u) = t;
  if (!P) return;
  Mat3 L = B.IA.bottomRightCorner<3, 3>();
  L.noalias() -= B.IA.bottomLeftCorner<3, 3>() * W;  // C - B^T W
  Vec3 fa = B.pA.tail<3>();
  fa.noalias() += L * B.c.tail<3>();
  fa.noalias() += W.transpose() * t;
  kernels::shiftLinearToParent(L, tq, fa, B.d, P->IA.data(), P->pA.data());
}

/// Pass 3 for a ball joint (ballBackwardStep): the angular acceleration follows from the
/// moment balance of the subtree, A wdot + B a'_lin = t (RBDA Table 7.1 pass 3 written out:
/// D^-1 (u - U^T a') = s^-1 (A^-1 (t - B a'_lin) - a'_ang)), so
///     wdot = A^-1 t - W a'_lin,  qdd = s^-1 (wdot - a'_ang),  a = [wdot; a'_lin].
EIGEN_ALWAYS_INLINE void ballForwardStep(ArticulatedBody& B, double* qdd) {
  const Eigen::Map<const Mat3> Ainv(B.Dinv), W(B.U), sinv(B.U + 9);
  Vec3 wdot = Ainv * Eigen::Map<const Vec3>(B.u);
  wdot.noalias() -= W * B.a.tail<3>();
  Eigen::Map<Vec3> out(qdd);
  out.noalias() = sinv * (wdot - B.a.head<3>());
  B.a.head<3>() = wdot;
}

/// Pass 2 for a body whose joint projects nothing out (a weld, or every DOF prescribed in
/// hybrid dynamics): its whole articulated inertia rides on the parent, IA_p += X^T IA X,
/// pA_p += X^T (pA + IA c).
EIGEN_ALWAYS_INLINE void rigidToParent(const ArticulatedBody& B, ArticulatedBody& P) {
  alignas(16) double pa[6];
  kernels::inertiaApply(B.IA.data(), B.c.data(), B.pA.data(), pa);
  kernels::shiftToParent(B.IA.data(), pa, B.d, P.IA.data(), P.pA.data());
}

/// A rigid-body inertia about a point at d from the parent's origin (same axes) re-expressed
/// about the parent's origin (RBDA eq. 2.68 inverse with E = 1, Inertia::transformedToParent):
/// h' = h + m d, Ibar' = Ibar - [d]x [h]x - [h']x [d]x, and with [a]x [b]x = b a^T - (a . b) 1,
///     Ibar' = Ibar - (h d^T + d h^T + m d d^T) + (2 d . h + m d . d) 1
/// (symmetric: upper triangle, mirrored).
EIGEN_ALWAYS_INLINE void shiftedInertia(const Inertia& I, const Vec3& d, double& m, Mat3& Ib, Vec3& h) {
  m = I.m;
  const Vec3 h0 = I.h;
  const double s = 2.0 * d.dot(h0) + m * d.dot(d);
  for (int j = 0; j < 3; ++j)
    for (int k = j; k < 3; ++k) {
      const double x = I.Ibar(j, k) - (h0[j] * d[k] + d[j] * h0[k] + m * d[j] * d[k]);
      Ib(j, k) = Ib(k, j) = j == k ? x + s : x;
    }
  h = h0 + m * d;
}

/// Pass 2 for a rigid body (B.rigid: hybrid dynamics with every DOF of its subtree prescribed,
/// so the subtree's articulated inertia is the composite rigid-body inertia Ic, RBDA sec. 9.2
/// with n = 0 all the way down): pa = pA + Ic c, then Ic moves to the parent's origin
/// (shiftedInertia) and is added to the parent's Ic (a rigid parent: ten numbers, not 36) or
/// to its IA as a 6 x 6; pA_p += X^T pa = [n + d x f; f]. The same sums as rigidToParent on the
/// 6 x 6 form, in a different order.
EIGEN_ALWAYS_INLINE void rigidCompositeToParent(const ArticulatedBody& B, ArticulatedBody& P) {
  const Force pa = B.pA + inertiaTimes(B.Ic, B.c);
  double m;
  Mat3 Ib;
  Vec3 h;
  shiftedInertia(B.Ic, B.d, m, Ib, h);
  if (P.rigid) {
    P.Ic.m += m;
    P.Ic.h += h;
    P.Ic.Ibar += Ib;
  } else {
    alignas(32) Mat6 K;
    inertiaMatrix(m, Ib, h, K);
    kernels::addMat6(P.IA.data(), K.data());
  }
  P.pA.head<3>() += pa.head<3>() + cross(B.d, pa.tail<3>());
  P.pA.tail<3>() += pa.tail<3>();
}

/// Pass 2 for a free root (S = 1 in its own frame): U = D = IA, u = tau - pA; keeps the
/// Cholesky factor of IA in B.Dinv for pass 3, which needs only IA^-1 u. Nothing to pass on.
EIGEN_ALWAYS_INLINE void backwardStepFreeRoot(ArticulatedBody& B, const double* tau) {
  Eigen::Map<Vec6> u(B.u);
  u = Eigen::Map<const Vec6>(tau) - B.pA;
  Eigen::Map<Mat6> L(B.Dinv);
  L = B.IA;
  choleskyFactor<6>(B.Dinv);
}

/// a' = X a_p + c for body B (a root: a0 in its frame, set by pass 1, + c).
EIGEN_ALWAYS_INLINE void startAcceleration(ArticulatedBody& B, const ArticulatedBody* P) {
  B.a = (P ? shiftedMotion(P->a, B.d) : B.a) + B.c;
}

/// Pass 3 for body B (RBDA Table 7.1, third loop) with N DOFs: from a' = X a_p + c (B.a on
/// entry), qdd = D^-1 (u - U^T a') into qddF, and B.a = a' + S qdd.
template <int N>
EIGEN_ALWAYS_INLINE void forwardStep(ArticulatedBody& B, double* qddF) {
  const Eigen::Map<const Mat6N<N>> S(B.S), U(B.U);
  VecN<N> r = Eigen::Map<const VecN<N>>(B.u);
  r.noalias() -= U.transpose() * B.a;
  const VecN<N> qdd = Eigen::Map<const MatNN<N>>(B.Dinv) * r;
  Eigen::Map<VecN<N>> out(qddF);
  out = qdd;
  if (B.angular)
    B.a.head<3>().noalias() += S.template topRows<3>() * qdd;
  else
    B.a.noalias() += S * qdd;
}

/// Pass 3 for a free root: qdd = IA^-1 (u - IA a') = IA^-1 u - a', a = a' + qdd = IA^-1 u.
EIGEN_ALWAYS_INLINE void forwardStepFreeRoot(ArticulatedBody& B, double* qdd) {
  Vec6 x = Eigen::Map<const Vec6>(B.u);
  choleskySolve<6>(B.Dinv, x.data());
  Eigen::Map<Vec6> out(qdd);
  out = x - B.a;
  B.a = x;
}

}  // namespace anthrodyn::detail
