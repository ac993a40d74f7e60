// Savitzky-Golay differentiation on the configuration manifold.
#include <gtest/gtest.h>

#include <cmath>

#include "core/mocap/savitzky_golay.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

using anthrodyn::test::kPi;

/// Two independent trees: a revolute pendulum body and a free body.
Model twoBodies() {
  Model m;
  const Inertia I = Inertia::fromMassComInertia(1.0, Vec3(0.1, 0, 0), Mat3::Identity() * 0.01);
  m.addBody(-1, Joint::revolute(Vec3::UnitY()), Transform(), I, "pendulum", "hinge");
  m.addBody(-1, Joint::free(), Transform(), I, "floater", "free");
  return m;
}

}  // namespace

TEST(Differentiate, PolynomialsOfTheFilterDegreeAreExactEverywhere) {
  // Cubic SG reproduces cubic signals exactly, also on the shifted windows at the ends.
  const Model m = twoBodies();
  const double dt = 1.0 / 120.0;
  const int N = 60;
  MatX q(N, m.nq), v, a;
  const Vec3 n = Vec3(1, -2, 0.5).normalized();
  auto s = [](double t) { return 0.3 - 1.2 * t + 2.0 * t * t - 1.5 * t * t * t; };
  auto sd = [](double t) { return -1.2 + 4.0 * t - 4.5 * t * t; };
  auto sdd = [](double t) { return 4.0 - 9.0 * t; };
  const Vec6 dir = (Vec6() << n, Vec3(0.2, -0.4, 1.0)).finished();
  VecX q0 = m.neutral();
  for (int k = 0; k < N; ++k) {
    const double t = k * dt;
    VecX u = VecX::Zero(m.nv), qk(m.nq);
    u[0] = s(t);
    u.tail<6>() = s(t) * dir;  // free body: q0 (+) s(t) xi_dir, a one-parameter subgroup
    m.integrate(q0, u, 1.0, qk);
    q.row(k) = qk.transpose();
  }
  DifferentiateOptions opt;
  opt.cutoff_hz = 8.0;
  opt.order = 3;
  const SavitzkyGolay sg = differentiateTrajectory(m, q, dt, opt, v, a);
  EXPECT_GT(sg.halfWidth(), 3);
  double ev = 0, ea = 0;
  for (int k = 0; k < N; ++k) {
    const double t = k * dt;
    VecX vt(m.nv), at(m.nv);
    vt << sd(t), sd(t) * dir;  // body twist of exp(s(t) xi) is s'(t) xi (the exponents commute)
    at << sdd(t), sdd(t) * dir;
    ev = std::max(ev, (v.row(k).transpose() - vt).cwiseAbs().maxCoeff());
    ea = std::max(ea, (a.row(k).transpose() - at).cwiseAbs().maxCoeff());
  }
  // Exact up to rounding: weights ~ 1/dt^2 ~ 1e4 times data ~ 1 times eps ~ 1e-16 x window.
  EXPECT_LT(ev, 1e-8);
  EXPECT_LT(ea, 1e-6);
}

TEST(Differentiate, SinusoidErrorMatchesTheFilterResponse) {
  // Away from the ends the error on a sinusoid is exactly the filter's gain error, which
  // is what docs/mocap.md quotes as the differentiation error bound.
  const Model m = twoBodies();
  const double dt = 1.0 / 120.0, f = 2.0, w = 2 * kPi * f;
  const int N = 240;
  MatX q(N, m.nq), v, a;
  for (int k = 0; k < N; ++k) {
    VecX qk = m.neutral();
    qk[0] = 0.7 * std::sin(w * k * dt);
    q.row(k) = qk.transpose();
  }
  const SavitzkyGolay sg = differentiateTrajectory(m, q, dt, DifferentiateOptions{}, v, a);
  const double g1 = sg.relativeGain(1, f), g2 = sg.relativeGain(2, f);
  double e1 = 0, e2 = 0;
  for (int k = sg.halfWidth(); k < N - sg.halfWidth(); ++k) {
    e1 = std::max(e1, std::abs(v(k, 0) - g1 * 0.7 * w * std::cos(w * k * dt)));
    e2 = std::max(e2, std::abs(a(k, 0) + g2 * 0.7 * w * w * std::sin(w * k * dt)));
  }
  EXPECT_LT(e1, 1e-9 * 0.7 * w);
  EXPECT_LT(e2, 1e-7 * 0.7 * w * w);
  // And the gain error itself is small at 2 Hz for the default quintic 8 Hz filter
  // (0.34 %, see differentiate.hpp), while 20 Hz is strongly attenuated.
  EXPECT_LT(std::abs(1 - g2), 0.005);
  EXPECT_LT(sg.relativeGain(2, 20.0), 0.5);
}

TEST(Differentiate, CutoffChosenFromTheFrameRate) {
  const double dt = 1.0 / 120.0;
  for (double fc : {6.0, 8.0, 10.0}) {
    for (int order : {2, 3, 4}) {
      const int m = SavitzkyGolay::halfWidthForCutoff(fc, dt, order);
      const SavitzkyGolay sg(m, order, dt);
      // Adjacent half-widths change the cut-off by ~1/m, so the best is within ~10 %.
      EXPECT_NEAR(sg.cutoffHz() / fc, 1.0, 0.1) << fc << " " << order;
      EXPECT_NEAR(sg.relativeGain(0, sg.cutoffHz()), std::sqrt(0.5), 1e-9);
      // A longer window would lower the cut-off (monotone in m).
      EXPECT_LT(SavitzkyGolay(m + 1, order, dt).cutoffHz(), sg.cutoffHz());
    }
  }
}

TEST(Differentiate, RejectsBadInput) {
  EXPECT_THROW(SavitzkyGolay(1, 3, 0.01), std::invalid_argument);  // window 3 < 4 samples
  EXPECT_THROW(SavitzkyGolay(5, 1, 0.01), std::invalid_argument);
  EXPECT_THROW(SavitzkyGolay(5, 3, -1.0), std::invalid_argument);
  const Model m = twoBodies();
  MatX q(3, m.nq), v, a;
  for (int k = 0; k < 3; ++k) q.row(k) = m.neutral().transpose();
  EXPECT_THROW(differentiateTrajectory(m, q, 0.01, DifferentiateOptions{}, v, a), std::invalid_argument);
  MatX bad(10, m.nq + 1);
  EXPECT_THROW(differentiateTrajectory(m, bad, 0.01, DifferentiateOptions{}, v, a), std::invalid_argument);
}
