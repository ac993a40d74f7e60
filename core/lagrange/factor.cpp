// Baraff's tree-ordered block factorisation (Baraff 1996, sec. 7 "factor"): body pivots by
// block inverse, joint pivots Nc^-1, and the parent updates, plus Faure's Schur complement
// of the extra rows (docs/lagrange.md sec. 2).
#include "core/lagrange/lagrange.hpp"

#include <cmath>

#include "core/lagrange/lagrange_kernels.hpp"
#include "core/multibody/dispatch.hpp"
#include "core/spatial/cholesky.hpp"

namespace anthrodyn {

namespace {

// Joint pivot of a rotational joint: C = [0 Ca; 1 0] (linear directions first, then ma
// rotational columns Ca, 3 x ma). Baraff's Nc = C^T D^-1 C has the linear block
// (D^-1)_ll = Sl^-1, whose Schur complement in Nc is sigma = Ca^T A^-1 Ca, so
//     Nc^-1 = [Sl + W^T Ca sigma^-1 Ca^T W    W^T Ca sigma^-1]
//             [sigma^-1 Ca^T W                sigma^-1       ]
// Eliminating the joint adds Xup^T C Nc^-1 C^T Xup to the parent's D_p, and
//     C Nc^-1 C^T = blockdiag(0, Sl) + U sigma^-1 U^T,   U = [Ca; W^T Ca]  (6 x ma),
// so the update is the linear rows' plus the rank-ma term K sigma^-1 K^T with K = Xup^T U:
// ma force transforms, no 6 x 6 congruence (both in kernels::addJointToParent,
// lagrange_kernels.hpp; the body pivot's inverse is kernels::invertPivot).
// Euler and spherical joints (ma = 0): Nc^-1 = Sl. X, Dp: null for a root.
template <int ma>
void rotationalJointPivot(const Mat3& Ainv, const Mat3& W, const Mat3& Sl, const MatS& C, const Transform* X,
                          Mat6& Ninv, Mat6* Dp) {
  Ninv.topLeftCorner<3, 3>() = Sl;
  kernels::Mat6N<ma> K;
  kernels::MatNN<ma> sinv;
  if constexpr (ma > 0) {
    using M3a = Eigen::Matrix<double, 3, ma>;
    using Ma3 = Eigen::Matrix<double, ma, 3>;
    using Maa = Eigen::Matrix<double, ma, ma>;
    const M3a Ca = C.template block<3, ma>(0, 3);
    const M3a AiCa = Ainv * Ca;
    const Maa sigma = Ca.transpose() * AiCa;
    sinv = sigma.inverse();  // ma <= 3: closed form
    const Ma3 CW = Ca.transpose() * W;
    const Ma3 Nrl = sinv * CW;  // (Nc^-1)_rl = sigma^-1 Ca^T W
    Ninv.template topLeftCorner<3, 3>().noalias() += CW.transpose() * Nrl;
    Ninv.template block<ma, 3>(3, 0) = Nrl;
    Ninv.template block<3, ma>(0, 3) = Nrl.transpose();
    Ninv.template block<ma, ma>(3, 3) = sinv;
    if (!Dp) return;
    // K = Xup^T U, column k: f = E^T (W^T Ca)_k, n = E^T Ca_k + r x f.
    const Mat3 Et = X->E.transpose();
    for (int k = 0; k < ma; ++k) {
      const Vec3 f = Et * CW.row(k).transpose();
      K.col(k).template head<3>() = Et * Ca.col(k) + X->r.cross(f);
      K.col(k).template tail<3>() = f;
    }
  }
  if (Dp) kernels::addJointToParent<ma>(*X, Sl, K, sinv, *Dp);
}

// Any other joint (prismatic, free with prescribed DOFs): Nc = C^T D^-1 C by products,
// its Cholesky inverse, and C Nc^-1 C^T.
void genericJointPivot(const Mat6& Dinv, const MatS& C, Mat6& Ninv, Mat6& P) {
  const int m = static_cast<int>(C.cols());
  MatS Jb;
  Jb.noalias() = Dinv * C;  // 6 x m: D^-1 C
  double Nc[36];            // C^T D^-1 C, leading dimension 6
  for (int b = 0; b < m; ++b)
    for (int a = b; a < m; ++a) Nc[a + 6 * b] = C.col(a).dot(Jb.col(b));
  spdInverse<kDynamicSize>(Nc, Ninv.data(), 6, 6, m);  // Nc^-1 in Ninv's top-left m x m
  MatS G;
  G.noalias() = C * Ninv.topLeftCorner(m, m);
  P.noalias() = G * C.transpose();
}


}  // namespace

// A leaf's pivot is its own inertia at every call (body coordinates): inverted once, when
// the workspace is sized, into leaf_pivot_ (forwardGroups' copy) and full_.
void LagrangeDynamics::invertLeafPivots(const Model& model) {
  leaf_pivot_.clear();
  for (int i = 0; i < N_; ++i) {
    if (!leaf_[i]) continue;
    Pivot pv;
    kernels::invertPivot(model.inertia[i].matrix(), pv.Ainv, pv.W, pv.Sl, pv.Dinv);
    leaf_pivot_of_[i] = static_cast<int>(leaf_pivot_.size());
    leaf_pivot_.push_back(pv);
    BodyWork& b = full_.at(i);
    b.D = model.inertia[i].matrix();
    b.Dinv = pv.Dinv;
    b.Ainv = pv.Ainv;
    b.W = pv.W;
    b.Sl = pv.Sl;
  }
}

// Baraff 1996, sec. 7 ("factor"): nodes in children-first order; for body i (whose child
// joint nodes are already eliminated) D_i = M_i - sum J_c^T D_c J_c; its joint node c_i has
// D_c = -C^T D_i^-1 C (= -Nc) and off-diagonal J_c = D_c^-1 H_{c,p} with H_{c,p} = -K^T,
// K = Xup^T C. Eliminating c_i adds K Nc^-1 K^T to the parent's block: no fill-in.
void LagrangeDynamics::factor(int b0, int b1) {
  for (int i = b1 - 1; i >= b0; --i) {
    // Leaves keep D_i = M_i: their D^-1 (and A^-1, W, Sl) are the constructor's.
    BodyWork& b = w_->at(i);
    if (!leaf_[i]) kernels::invertPivot(b.D, b.Ainv, b.W, b.Sl, b.Dinv);
    const MatS& C = b.C;
    const int m = static_cast<int>(C.cols());
    if (m == 0) continue;
    Mat6& Ninv = b.Ninv;
    const int p = parent_[i];
    if (rotational_[i]) {
      const Transform* X = p >= 0 ? &b.Xup : nullptr;
      Mat6* Dp = p >= 0 ? &w_->at(p).D : nullptr;
      withJointSize<0, 1, 2, 3>(m - 3, [&](auto MA) {  // ma rotational rows after the three linear ones
        rotationalJointPivot<decltype(MA)::value>(b.Ainv, b.W, b.Sl, C, X, Ninv, Dp);
      });
    } else {
      Mat6 P;  // C Nc^-1 C^T: eliminating joint i adds Xup^T P Xup = K Nc^-1 K^T to D_p
      genericJointPivot(b.Dinv, C, Ninv, P);
      if (p >= 0) addTransformedInertiaToParent(b.Xup, P, w_->at(p).D);
    }
  }
  // Faure: Y = H^-1 [G^T; 0] column by column (l tree solves) and the Schur complement G Y.
  if (l_ == 0) return;
  for (int k = 0; k < l_; ++k) {
    auto yb = Yb_.col(k);
    auto yc = Yc_.col(k);
    yb.setZero();
    yc.setZero();
    const ConstraintRow& rw = rows_[k];
    if (rw.bodyA >= 0) yb.segment<6>(6 * rw.bodyA) += rw.gA;
    if (rw.bodyB >= 0) yb.segment<6>(6 * rw.bodyB) += rw.gB;
    treeSolve(yb.data(), yc.data(), 0, N_);
  }
  for (int j = 0; j < l_; ++j) {
    const ConstraintRow& rw = rows_[j];
    for (int k = 0; k < l_; ++k) {
      double s = 0.0;
      if (rw.bodyA >= 0) s += rw.gA.dot(Yb_.col(k).segment<6>(6 * rw.bodyA));
      if (rw.bodyB >= 0) s += rw.gB.dot(Yb_.col(k).segment<6>(6 * rw.bodyB));
      schur_(j, k) = s;
    }
  }
  schur_ldlt_.compute(schur_);
}

}  // namespace anthrodyn
