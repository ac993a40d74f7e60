// Maximal-coordinate state: the reduced <-> body-state maps, and the drift of the
// maximal-coordinate integrator (Baumgarte + projection) over long runs.
#include <gtest/gtest.h>

#include <cmath>

#include "core/anthrodyn.hpp"
#include "core/human/human.hpp"
#include "core/lagrange/maximal.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::relDiff;

namespace {

double poseDiff(const BodyStates& a, const BodyStates& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.X0.size(); ++i) {
    worst = std::max(worst, (a.X0[i].E - b.X0[i].E).norm());
    worst = std::max(worst, (a.X0[i].r - b.X0[i].r).norm());
  }
  return worst;
}
double twistDiff(const BodyStates& a, const BodyStates& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.v.size(); ++i) worst = std::max(worst, (a.v[i] - b.v[i]).norm());
  return worst;
}

}  // namespace

TEST(Maximal, ReducedToBodyStatesAndBackIsExact) {
  // Every joint type. With the true q as the guess the Gauss-Newton fits start at the
  // solution: q and v come back to rounding (1e-12; angles of order pi, unit quaternions).
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 24, seed != 2u);
    const VecX q = model.randomConfiguration(rng);
    const VecX v = test::randomVector(rng, model.nv);
    BodyStates s;
    reducedToBodyStates(model, q, v, s);
    VecX q2, v2;
    bodyStatesToReduced(model, s, q2, v2, &q);
    EXPECT_LT(relDiff(q, q2), 1e-12) << "seed " << seed;
    EXPECT_LT(relDiff(v, v2), 1e-11) << "seed " << seed;
    // And forward again: the same body states.
    BodyStates s2;
    reducedToBodyStates(model, q2, v2, s2);
    EXPECT_LT(poseDiff(s, s2), 1e-12);
    EXPECT_LT(twistDiff(s, s2), 1e-11);
  }
}

TEST(Maximal, HumanRoundTripWithoutGuess) {
  // No guess: the fit starts at zero angles and must still land on a configuration that
  // reproduces the body states (angle triples are unique within the human's joint limits).
  const Model model = buildHuman(HumanParams{});
  std::mt19937 rng(7);
  const VecX q = model.randomConfiguration(rng);
  const VecX v = test::randomVector(rng, model.nv);
  BodyStates s, s2;
  reducedToBodyStates(model, q, v, s);
  VecX q2, v2;
  bodyStatesToReduced(model, s, q2, v2);
  reducedToBodyStates(model, q2, v2, s2);
  EXPECT_LT(poseDiff(s, s2), 1e-12);
  EXPECT_LT(twistDiff(s, s2), 1e-11);
}

// Under AddressSanitizer (scripts/test.sh's sanitizer stage, where this run is 85x slower: 130 s)
// the same code runs for 1 s; the 10-s bound is checked by the Release suite.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kDriftSteps = 1000;
#else
constexpr int kDriftSteps = 10000;
#endif

TEST(Maximal, DriftStaysBelowMicrometreOverTenSeconds) {
  // The human with its pelvis pinned to the world (an extra, Faure row), random initial
  // velocities and a joint-space PD hold (tau = -20 q - 2 v, recomputed from the fitted
  // reduced state every step; it keeps the Euler joints away from gimbal lock, where the
  // ODE itself is singular): 10 s at 1 ms.
  const Model model = buildHuman(HumanParams{});
  std::mt19937 rng(11);
  const VecX q = model.neutral();
  VecX v = test::randomVector(rng, model.nv, 0.5);
  v.segment<3>(3).setZero();  // pelvis origin at rest: it is pinned
  Data d(model);
  forwardKinematics(model, d, q);
  const Vec3 pin = bodyPointWorld(d, 0, Vec3::Zero());
  VecX tau(model.nv), qr, vr;
  for (bool projection : {false, true}) {
    MaximalSimulator sim(model);
    sim.dynamics().addWorldPin(0, Vec3::Zero(), pin);
    sim.setProjection(projection);
    sim.setReducedState(q, v);
    ConstraintDrift worst;
    for (int k = 0; k < kDriftSteps; ++k) {
      sim.reducedState(qr, vr);
      for (int j = 0; j < model.nv; ++j) {
        const int iq = model.qIndexOfDof(j);
        tau[j] = iq >= 0 ? -20.0 * qr[iq] - 2.0 * vr[j] : 0.0;
      }
      sim.step(1e-3, tau);
      const ConstraintDrift dr = sim.drift();
      ASSERT_TRUE(std::isfinite(dr.joint_position) && std::isfinite(dr.extra_position)) << "step " << k;
      worst.joint_position = std::max(worst.joint_position, dr.joint_position);
      worst.joint_rotation = std::max(worst.joint_rotation, dr.joint_rotation);
      worst.extra_position = std::max(worst.extra_position, dr.extra_position);
      worst.joint_velocity = std::max(worst.joint_velocity, dr.joint_velocity);
    }
    const std::string tag = projection ? "projection" : "baumgarte";
    RecordProperty(tag + "_joint_position_m", std::to_string(worst.joint_position));
    RecordProperty(tag + "_joint_rotation_rad", std::to_string(worst.joint_rotation));
    RecordProperty(tag + "_pin_m", std::to_string(worst.extra_position));
    std::printf("%s: max over %g s: joint drift %.3g m, %.3g rad; pin %.3g m; joint velocity %.3g\n", tag.c_str(),
                kDriftSteps * 1e-3, worst.joint_position, worst.joint_rotation, worst.extra_position, worst.joint_velocity);
    if (projection) {
      EXPECT_LT(worst.joint_position, 1e-6);
      EXPECT_LT(worst.extra_position, 1e-6);
      EXPECT_LT(worst.joint_rotation, 1e-6);
    } else {
      // Baumgarte alone (alpha = beta = 20/s) at dt = 1 ms balances the O(dt) drift of
      // each step at the 1e-4..1e-3 m level: bounded, but far from the 1e-6 of projection.
      EXPECT_LT(worst.joint_position, 1e-2);
      EXPECT_LT(worst.extra_position, 1e-2);
      EXPECT_GT(worst.joint_position, 1e-6);  // (else the projection would be pointless)
    }
  }
}

TEST(Maximal, ConvergesToTheReducedSolutionAtFirstOrder) {
  // Short run without torques: the maximal integrator (semi-implicit Euler, first order)
  // converges to the reduced RK4 solution (RK4 at 1 ms, error far below the maximal one):
  // halving dt must halve the error (order 1). A bounded but non-converging error (a wrong
  // term) fails the ratio, however small it is.
  const Model model = makeHumanoidTree();
  std::mt19937 rng(13);
  const VecX v0 = test::randomVector(rng, model.nv, 0.5);
  const VecX tau = VecX::Zero(model.nv);
  const double T = 0.1;
  VecX qT = model.neutral(), vT = v0;
  Data d(model);
  IntegratorWorkspace w(model);
  for (int k = 0; k < 100; ++k)
    stepRK4(model, w, qT, vT, T / 100, [&](const VecX& qs, const VecX& vs, VecX& a) { a = aba(model, d, qs, vs, tau); });
  auto error = [&](int steps, double& ev) {
    MaximalSimulator sim(model);
    sim.setReducedState(model.neutral(), v0);
    for (int k = 0; k < steps; ++k) sim.step(T / steps, tau);
    VecX qm, vm, dq;
    sim.reducedState(qm, vm);
    model.difference(qT, qm, dq);
    ev = (vT - vm).norm();
    return dq.norm();
  };
  double ev1 = 0.0, ev2 = 0.0;
  const double e1 = error(500, ev1), e2 = error(1000, ev2);
  std::printf("maximal vs reduced after %.1f s: dt = 0.2 ms |dq| = %.3g |dv| = %.3g; 0.1 ms |dq| = %.3g |dv| = %.3g\n",
              T, e1, ev1, e2, ev2);
  EXPECT_NEAR(e1 / e2, 2.0, 0.2);
  EXPECT_NEAR(ev1 / ev2, 2.0, 0.2);
}
