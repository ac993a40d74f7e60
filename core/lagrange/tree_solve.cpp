// Baraff's solve over the factored tree (Baraff 1996, sec. 7 "solve"), Faure's correction
// for the extra rows, and the outputs: body accelerations, joint accelerations, joint
// forces and torques (docs/lagrange.md).
#include "core/lagrange/lagrange.hpp"

#include "core/multibody/dispatch.hpp"

namespace anthrodyn {

namespace {

// One body of Baraff's solve with m_i = M rows known at compile time (C: 6 x M, column-major
// with leading dimension 6; Nc^-1: the top-left M x M of a 6 x 6 block).
// Not inlined into treeSolve: with all six sizes inlined, GCC stops inlining the Eigen
// products inside them (its function-growth limits) and the solve costs ~2500 more
// instructions per human (callgrind, 16-body human: 42.7k per forwardDynamics call out of
// line, 45.2k inlined).
template <int M, bool Rotational>
struct JointStep {
  using MatC = Eigen::Matrix<double, 6, M>;
  using MatN = Eigen::Matrix<double, M, M>;
  using VecM = Eigen::Matrix<double, M, 1>;
  static constexpr int ma = M - 3;

  // C^T x and C y; a rotational joint's C = [0 Ca; 1 0] (factor.cpp) needs only Ca (3 x ma).
  static EIGEN_ALWAYS_INLINE VecM ct(const Eigen::Map<const MatC>& C, const Vec6& x) {
    if constexpr (Rotational) {
      VecM y;
      y.template head<3>() = x.tail<3>();
      if constexpr (ma > 0) y.template tail<ma>().noalias() = C.template block<3, ma>(0, 3).transpose() * x.head<3>();
      return y;
    } else {
      return C.transpose() * x;
    }
  }
  static EIGEN_ALWAYS_INLINE Vec6 c(const Eigen::Map<const MatC>& C, const VecM& y) {
    if constexpr (Rotational) {
      Vec6 f;
      if constexpr (ma > 0)
        f.head<3>().noalias() = C.template block<3, ma>(0, 3) * y.template tail<ma>();
      else
        f.head<3>().setZero();
      f.tail<3>() = y.template head<3>();
      return f;
    } else {
      return C * y;
    }
  }

  // Children first: z_c -= C^T w (w = D^-1 z_b), t = Nc^-1 z_c -> zc, z_p -= Xup^T C t.
  EIGEN_DONT_INLINE static void up(const MatS& Cs, const Mat6& Ns, const Transform& Xup, const Vec6& w, double* zc, double* zp) {
    const Eigen::Map<const MatC> C(Cs.data());
    const Eigen::Map<const MatN, 0, Eigen::OuterStride<6>> Ninv(Ns.data());
    Eigen::Map<VecM> z(zc);
    z -= ct(C, w);
    const VecM t = Ninv * z;
    z = t;
    if (zp) Eigen::Map<Vec6>(zp) -= Xup.applyTransposeForce(c(C, t));
  }
  // Parents first: x_c = -t - Nc^-1 C^T (Xup x_p) -> zc, x_b = w - D^-1 C x_c.
  EIGEN_DONT_INLINE static void down(const MatS& Cs, const Mat6& Ns, const Mat6& Dinv, const Transform& Xup, const double* xp,
                   double* zc, double* xb) {
    const Eigen::Map<const MatC> C(Cs.data());
    const Eigen::Map<const MatN, 0, Eigen::OuterStride<6>> Ninv(Ns.data());
    Eigen::Map<VecM> z(zc);
    VecM y = -z;
    if (xp) {
      const Motion u = Xup.apply(Eigen::Map<const Vec6>(xp));
      const VecM cu = ct(C, u);
      y.noalias() -= Ninv * cu;
    }
    z = y;
    const Force Cy = c(C, y);
    Eigen::Map<Vec6>(xb).noalias() -= Dinv * Cy;
  }
};

}  // namespace

// Baraff 1996, sec. 7 ("solve"): forward substitution children-first, then pivots and
// back substitution parents-first, over the whole trees [b0, b1). In/out: xb (6 per body)
// and xc (6 per joint, first m_i), body b0 first.
void LagrangeDynamics::treeSolve(double* xb, double* xc, int b0, int b1) const {
  for (int i = b1 - 1; i >= b0; --i) {
    Eigen::Map<Vec6> zb(xb + 6 * (i - b0));
    const BodyWork& b = w_->at(i);
    const Vec6 w = b.Dinv * zb;  // kept in xb until the second pass
    zb = w;
    const int p = parent_[i];
    double* zc = xc + 6 * (i - b0);
    double* zp = p >= 0 ? xb + 6 * (p - b0) : nullptr;
    const Transform& X = b.Xup;
    const int m = static_cast<int>(b.C.cols());
    if (rotational_[i])  // m >= 3
      withJointSize<3, 4, 5, 6>(m, [&](auto M) { JointStep<decltype(M)::value, true>::up(b.C, b.Ninv, X, w, zc, zp); });
    else if (m > 0)
      withJointSize<1, 2, 3, 4, 5, 6>(m, [&](auto M) {
        JointStep<decltype(M)::value, false>::up(b.C, b.Ninv, X, w, zc, zp);
      });
  }
  for (int i = b0; i < b1; ++i) {
    const int p = parent_[i];
    double* zc = xc + 6 * (i - b0);
    double* xi = xb + 6 * (i - b0);
    const double* xp = p >= 0 ? xb + 6 * (p - b0) : nullptr;
    const BodyWork& b = w_->at(i);
    const Transform& X = b.Xup;
    const int m = static_cast<int>(b.C.cols());
    if (rotational_[i])
      withJointSize<3, 4, 5, 6>(m, [&](auto M) {
        JointStep<decltype(M)::value, true>::down(b.C, b.Ninv, b.Dinv, X, xp, zc, xi);
      });
    else if (m > 0)  // (no rows: x_b = w)
      withJointSize<1, 2, 3, 4, 5, 6>(m, [&](auto M) {
        JointStep<decltype(M)::value, false>::down(b.C, b.Ninv, b.Dinv, X, xp, zc, xi);
      });
  }
}

// x = x0 - Y mu with (G Y) mu = G x0 - r (Faure 1999, the loop-closure Schur complement).
void LagrangeDynamics::faureSolve(const VecX& r_extra) {
  if (l_ == 0) return;
  for (int j = 0; j < l_; ++j) {
    const ConstraintRow& rw = rows_[j];
    double s = -r_extra[j];
    if (rw.bodyA >= 0) s += rw.gA.dot(full_.xb.segment<6>(6 * rw.bodyA));
    if (rw.bodyB >= 0) s += rw.gB.dot(full_.xb.segment<6>(6 * rw.bodyB));
    mu_[j] = s;
  }
  schur_ldlt_.solveInPlace(mu_);
  full_.xb.noalias() -= Yb_ * mu_;
  full_.xc.noalias() -= Yc_ * mu_;
}

// The whole scene (full_): after assembleMaximal, or forwardDynamics with extra rows.
const std::vector<Motion>& LagrangeDynamics::solveAccelerations() {
  w_ = &full_;
  VecX& xb = full_.xb;
  VecX& xc = full_.xc;
  const double al = baumgarte_.alpha, be2 = baumgarte_.beta * baumgarte_.beta;
  for (int i = 0; i < N_; ++i) {
    xb.segment<6>(6 * i) = full_.at(i).fknown;
    xc.segment<6>(6 * i) = full_.at(i).r;  // the first m_i entries are the joint's rows
    if (baumgarte_tree_) {
      const int m = static_cast<int>(full_.at(i).C.cols());
      xc.segment(6 * i, m) -= 2.0 * al * verr_[i] + be2 * perr_[i];
    }
  }
  treeSolve(xb.data(), xc.data(), 0, N_);
  for (int j = 0; j < l_; ++j) r_extra_[j] = rows_[j].gamma - 2.0 * al * rows_[j].phidot - be2 * rows_[j].phi;
  faureSolve(r_extra_);
  for (int i = 0; i < N_; ++i) {  // a_i = a_g,i - X0_i a0, X0 a0 = [0; g_i] (a0 has no angular part)
    abody_[i] = xb.segment<6>(6 * i);
    abody_[i].tail<3>() -= full_.at(i).g;
  }
  lambda_extra_ = -mu_;
  return abody_;
}

const std::vector<Motion>& LagrangeDynamics::solveProjection(bool velocity_level) {
  w_ = &full_;
  VecX& xb = full_.xb;
  VecX& xc = full_.xc;
  for (int i = 0; i < N_; ++i) {
    xb.segment<6>(6 * i).setZero();
    const int m = static_cast<int>(full_.at(i).C.cols());
    xc.segment(6 * i, m) = velocity_level ? -verr_[i] : -perr_[i];
  }
  treeSolve(xb.data(), xc.data(), 0, N_);
  for (int j = 0; j < l_; ++j) r_extra_[j] = velocity_level ? -rows_[j].phidot : -rows_[j].phi;
  faureSolve(r_extra_);
  for (int i = 0; i < N_; ++i) delta_[i] = xb.segment<6>(6 * i);
  return delta_;
}

namespace {

// Generic joint i (prismatic, free, spherical, fixed) with nv_i = NV known at compile time:
// f = C lambda + F tau and qdd = F^T (a_i - Xup a_p - c_i), the joint's own coordinates of the
// relative acceleration (F^T S = 1, F^T T = 0).
template <int NV>
void jointOutputs(const MatS& Fs, const Force& fa, const Force& fc, const Motion& arel, double* qdd, Force& f) {
  using MatF = Eigen::Matrix<double, 6, NV>;
  const Eigen::Map<const MatF> F(Fs.data());
  f = fc + fa;
  Eigen::Map<Eigen::Matrix<double, NV, 1>>(qdd).noalias() = F.transpose() * arel;
}

template <int M>
Force constraintForce(const MatS& Cs, const double* xc) {
  return -(Eigen::Map<const Eigen::Matrix<double, 6, M>>(Cs.data()) * Eigen::Map<const Eigen::Matrix<double, M, 1>>(xc));
}

}  // namespace

// Outputs per joint: f = C lambda + F tau (lambda = -x_c), qdd = F^T (a_i - Xup a_p - c_i),
// and S^T f = tau + S^T C lambda = tau plus the multipliers of the prescribed rows, exactly
// (S^T T = 0 and S^T F = 1: the prescribed columns of C are columns of F).
// Bodies [b0, b1) (whole trees), from the current Work.
void LagrangeDynamics::finishOutputs(const Model& model, const VecX& tau, int b0, int b1) {
  Work& w = *w_;
  for (int i = b0; i < b1; ++i) {
    const int p = parent_[i], iv = model.idx_v[i];
    const double* xc = w.xcAt(i);
    const BodyWork& bw = w.at(i);
    const MatS& C = bw.C;
    const int m = static_cast<int>(C.cols()), nT = nT_[i];
    const int nvi = model.joints[i].nv;
    for (int k = 0, row = nT; k < nvi; ++k) {
      jtau_[iv + k] = tau[iv + k];
      if (nP_[i] > 0 && prescribed_[iv + k]) jtau_[iv + k] -= xc[row++];
    }
    const Eigen::Map<const Motion> ai(w.xbAt(i));
    if (rotational_[i]) {  // C = [0 Ca; 1 0], F = [Fa; 0]: only angular parts of the accelerations
      Vec3 n = bw.fact.head<3>();
      for (int c = 3; c < m; ++c) n -= xc[c] * C.col(c).head<3>();
      fjoint_[i].head<3>() = n;
      fjoint_[i].tail<3>() = -Eigen::Map<const Vec3>(xc);
      if (nvi == 0) continue;
      Vec3 arel = ai.head<3>() - bw.c.head<3>();  // a_p of the world: a0 = [0; .]
      if (p >= 0) arel.noalias() -= bw.Xup.E * Eigen::Map<const Vec3>(w.xbAt(p));
      for (int k = 0; k < nvi; ++k) qdd_[iv + k] = bw.F.col(k).head<3>().dot(arel);
      continue;
    }
    const Force fc = m == 0 ? Force::Zero().eval()  // C lambda
                            : withJointSize<1, 2, 3, 4, 5, 6>(m, [&](auto M) {
                                return constraintForce<decltype(M)::value>(C, xc);
                              });
    if (nvi == 0) {
      fjoint_[i] = fc;
      continue;
    }
    const Motion arel = ai -
                        (p < 0 ? spatial(Vec3::Zero(), bw.g) : bw.Xup.apply(Eigen::Map<const Vec6>(w.xbAt(p)))) -
                        bw.c;
    withJointSize<1, 2, 3, 6>(nvi, [&](auto NV) {
      jointOutputs<decltype(NV)::value>(bw.F, bw.fact, fc, arel, qdd_.data() + iv, fjoint_[i]);
    });
  }
}

}  // namespace anthrodyn
