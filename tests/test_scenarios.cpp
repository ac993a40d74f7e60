// Scenarios: the conservation laws and the motions they promise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <tuple>

#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/momentum.hpp"
#include "core/sim/scenarios.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

/// Sum over segments of |angular momentum about the whole-body CoM|: the scale against
/// which "total angular momentum = 0" is judged.
double segmentMomentumScale(const Simulator& sim) {
  const Model& m = sim.model();
  Data d(m);
  computeMomentum(m, d, sim.q(), sim.v());
  double s = 0.0;
  for (int i = 0; i < m.nbodies(); ++i) {
    const Force h = d.X0[i].applyTransposeForce(m.inertia[i].apply(d.v[i]));
    s += (h.head<3>() - d.com.cross(h.tail<3>())).norm();
  }
  return s;
}

double pelvisYaw(const Simulator& sim) {
  std::vector<double> p(7 * sim.model().nbodies());
  sim.bodyPoses(p.data());
  const Quat r(p[6], p[3], p[4], p[5]);  // w, x, y, z
  const Mat3 R = r.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

/// The whole body's rotational inertia about its CoM (world frame) at q: the angular
/// momentum about the CoM of a rigid rotation with unit world angular velocity e_k (the
/// free root's v = [R^T e_k; 0] with every joint at rest), column by column.
Mat3 compositeInertiaAboutCom(const Model& m, const VecX& q) {
  Data d(m);
  forwardKinematics(m, d, q);
  const Mat3 R = d.X0[0].rotation();  // pelvis (body 0, the free root) axes in world
  Mat3 I;
  for (int k = 0; k < 3; ++k) {
    VecX v = VecX::Zero(m.nv);
    v.head<3>() = R.transpose() * Vec3::Unit(k);
    computeMomentum(m, d, q, v);
    I.col(k) = d.L_com;
  }
  return I;
}

/// Total turn about the vertical of the pelvis over `blocks` x `per` steps at time step dt.
double pelvisTurn(Simulator& sim, int blocks, int per) {
  double yaw = pelvisYaw(sim), turned = 0.0;
  for (int k = 0; k < blocks; ++k) {
    sim.step(per);
    const double y = pelvisYaw(sim);
    turned += std::remainder(y - yaw, 2.0 * M_PI);
    yaw = y;
  }
  return turned;
}

}  // namespace

TEST(Scenarios, AstronautTurnsWithZeroAngularMomentum) {
  auto sim = makeScenario("astronaut", 1, Algorithm::ABA);
  EXPECT_LT(sim->activeDofs(), sim->model().nv);  // everything but the shoulders is locked
  double yaw = pelvisYaw(*sim), turned = 0.0, worst = 0.0, scale_max = 0.0;
  for (int k = 0; k < 60; ++k) {
    sim->step(100);
    const double y = pelvisYaw(*sim);
    turned += std::remainder(y - yaw, 2.0 * M_PI);
    yaw = y;
    const double scale = segmentMomentumScale(*sim);
    scale_max = std::max(scale_max, scale);
    worst = std::max(worst, sim->momentumWorld().head<3>().norm() / scale);
  }
  // Internal torques only: the total momentum stays at its initial value 0. RK4 at 1 ms
  // keeps it to truncation error; 1e-9 of the segments' own momenta.
  EXPECT_GT(scale_max, 1.0);  // the arms really move (segment momenta of several N m s)
  EXPECT_LT(worst, 1e-9);
  // The turn the physics gives: a reference integration at half the time step agrees
  // (RK4: the difference is truncation, O(dt^4)), and it is the documented 92.2 deg
  // (docs/control.md, rounded to the degree).
  auto fine = makeScenario("astronaut", 1, Algorithm::ABA);
  fine->setTimeStep(0.5 * sim->timeStep());
  const double turned_fine = pelvisTurn(*fine, 60, 200);
  std::printf("astronaut: turned %.6f deg (dt), %.6f deg (dt/2)\n", turned * 180 / M_PI, turned_fine * 180 / M_PI);
  EXPECT_LT(std::abs(turned - turned_fine), 1e-6);
  EXPECT_NEAR(std::abs(turned) * 180 / M_PI, 92.2, 0.5);
}

TEST(Scenarios, SomersaultConservesAngularMomentumAndSpinsFasterTucked) {
  auto sim = makeScenario("somersault", 1, Algorithm::ABA);
  const Vec3 L0 = sim->angularMomentumCom();
  const int wy = sim->dofIndex("pelvis_wy");
  double worst = 0.0, w_open = 0.0, w_tuck = 0.0, w_after = 0.0, pred_open = 0.0, pred_tuck = 0.0, pred_after = 0.0;
  for (int k = 1; k <= 1300; ++k) {
    sim->step(1);
    worst = std::max(worst, (sim->angularMomentumCom() - L0).norm() / L0.norm());
    auto predicted = [&] { return (compositeInertiaAboutCom(sim->model(), sim->q()).inverse() * L0)[1]; };
    if (k == 100) w_open = sim->v()[wy], pred_open = predicted();
    if (k == 600) w_tuck = sim->v()[wy], pred_tuck = predicted();
    if (k == 1200) w_after = sim->v()[wy], pred_after = predicted();
  }
  // Gravity acts through the CoM: L about the CoM is conserved (RK4 truncation << 1e-9).
  EXPECT_LT(worst, 1e-9);
  // With the joints at rest (open before 0.15 s and after 1.05 s, tucked 0.45-0.75 s) the
  // body rotates rigidly: w = I_com^-1 L from the model's own inertia at that posture (the
  // pelvis's lateral body axis stays the world y axis in this planar somersault).
  std::printf("somersault: w open %.6f, tucked %.6f, open again %.6f rad/s\n", w_open, w_tuck, w_after);
  for (const auto& [wy_sim, w_pred, what] : {std::tuple{w_open, pred_open, "open"},
                                              std::tuple{w_tuck, pred_tuck, "tucked"},
                                              std::tuple{w_after, pred_after, "open again"}})
    EXPECT_NEAR(wy_sim, w_pred, 1e-6 * w_pred) << what;
  // The documented numbers (docs/control.md): 4.0 -> 8.5 -> 4.0 rad/s.
  EXPECT_NEAR(w_open, 4.0, 0.05);
  EXPECT_NEAR(w_tuck, 8.5, 0.05);
  EXPECT_NEAR(w_after, 4.0, 0.05);
}

TEST(Scenarios, TwistReorientsWithZeroAngularMomentum) {
  auto sim = makeScenario("twist", 1, Algorithm::ABA);
  double yaw = pelvisYaw(*sim), turned = 0.0, worst = 0.0;
  for (int k = 0; k < 60; ++k) {
    sim->step(100);
    const double y = pelvisYaw(*sim);
    turned += std::remainder(y - yaw, 2.0 * M_PI);
    yaw = y;
    worst = std::max(worst, sim->momentumWorld().head<3>().norm() / segmentMomentumScale(*sim));
  }
  EXPECT_LT(worst, 1e-9);
  // As for the astronaut: a reference at dt/2 agrees, and the turn is the documented -84.4 deg.
  auto fine = makeScenario("twist", 1, Algorithm::ABA);
  fine->setTimeStep(0.5 * sim->timeStep());
  const double turned_fine = pelvisTurn(*fine, 60, 200);  // 6 s, as documented
  std::printf("twist: turned %.6f deg (dt), %.6f deg (dt/2)\n", turned * 180 / M_PI, turned_fine * 180 / M_PI);
  EXPECT_LT(std::abs(turned - turned_fine), 1e-6);
  EXPECT_NEAR(turned * 180 / M_PI, -84.4, 0.5);
}

TEST(Scenarios, EveryScenarioRunsForSeveralHumansAndBothAlgorithms) {
  for (const std::string& n : scenarioNames()) {
    for (Algorithm a : {Algorithm::ABA, Algorithm::Lagrange}) {
      auto sim = makeScenario(n, 2, a);
      EXPECT_EQ(sim->model().nv, 78);
      EXPECT_EQ(sim->algorithm(), a);
      sim->step(20);
      EXPECT_TRUE(sim->q().allFinite()) << n;
    }
    EXPECT_GT(scenarioDuration(n), 0.0);
    EXPECT_FALSE(scenarioDescription(n).empty());
  }
}

TEST(Scenarios, AbaAndLagrangeAgreeOnTheAstronaut) {
  auto a = makeScenario("astronaut", 1, Algorithm::ABA);
  auto b = makeScenario("astronaut", 1, Algorithm::Lagrange);
  a->step(300);
  b->step(300);
  // Two exact methods integrated identically: same trajectory up to rounding (1e-8).
  EXPECT_LT(test::relDiff(a->q(), b->q()), 1e-8);
}

TEST(Scenarios, FreefallCentreOfMassIsParabolic) {
  auto sim = makeScenario("freefall", 1);
  Data d(sim->model());
  computeCenterOfMass(sim->model(), d, sim->q(), sim->v());
  const Vec3 c0 = d.com, v0 = d.vcom;
  sim->step(1000);
  const double t = sim->time();
  // Internal forces only: the CoM path is a parabola. The limbs hit their range-of-motion
  // limits, whose law switches on inside steps (RK4 locally first order there), so the
  // integration error is ~1e-6 m after 1 s rather than the smooth-motion 1e-9: allow 1e-5.
  EXPECT_LT((sim->centerOfMass() - (c0 + v0 * t + 0.5 * Vec3(0, 0, -9.81) * t * t)).norm(), 1e-5);
}

TEST(Scenarios, BadNamesAndCountsThrow) {
  try {
    makeScenario("moonwalk", 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const std::string& n : scenarioNames()) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
  EXPECT_THROW(makeScenario("free", 0), std::invalid_argument);
  EXPECT_THROW(makeScenario("free", 1001), std::invalid_argument);
}

TEST(Scenarios, SquatJumpTakesOffFliesLandsAndComesToRest) {
  // docs/contact.md "Scenarios": squat (0.3-1.0 s), extension (1.3-1.55 s), flight, landing,
  // standing again. Release: the whole 3.5 s; under AddressSanitizer (~80x slower) up to 2.2 s,
  // past the landing.
#ifdef __SANITIZE_ADDRESS__
  const double t_end = 2.2;
#else
  const double t_end = 3.5;
#endif
  auto sim = makeScenario("squat-jump", 1);
  const Model& m = sim->model();
  const double g = -m.gravity.z();
  Data d(m);
  double z_stand = 0.0, z_to = 0.0, vz_to = 0.0, apex = -HUGE_VAL, t_to = -1.0, t_land = -1.0, deepest = 0.0;
  int flight_steps = 0;
  const int n = static_cast<int>(std::lround(t_end / sim->timeStep()));
  for (int k = 0; k < n; ++k) {
    computeCenterOfMass(m, d, sim->q(), sim->v());  // the state this step starts from
    const double t = sim->time();
    if (std::abs(t - 0.3) < 0.5 * sim->timeStep()) z_stand = d.com.z();  // settled, before the squat
    sim->step(1);
    ASSERT_TRUE(sim->q().allFinite()) << t;
    // footLoads() and contacts() are those of the step's first evaluation: of the state above.
    const bool airborne = sim->footLoads()[0].force.z() == 0.0 && sim->footLoads()[1].force.z() == 0.0;
    EXPECT_EQ(airborne, sim->contactCount() == 0) << t;
    for (int c = 0; c < sim->contactCount(); ++c) deepest = std::max(deepest, sim->contacts()[c].depth);
    if (airborne && t > 1.0 && t_land < 0.0) {  // (at t = 0 the soles just touch: no contact yet)
      if (t_to < 0.0) t_to = t, z_to = d.com.z(), vz_to = d.vcom.z();
      ++flight_steps;
      apex = std::max(apex, d.com.z());
    } else if (!airborne && t_to >= 0.0 && t_land < 0.0) {
      t_land = t;
    }
  }
  const double rise = apex - z_stand, ballistic = vz_to * vz_to / (2.0 * g);
  std::printf("squat-jump: standing CoM %.4f m, take-off at %.3f s (CoM %.4f m, vz %.4f m/s), landing at %.3f s; "
              "CoM rise %.4f m above standing, %.4f m above take-off (ballistic %.4f m); deepest contact %.2f mm\n",
              z_stand, t_to, z_to, vz_to, t_land, rise, apex - z_to, ballistic, 1e3 * deepest);
  // Take-off after the extension starts, one stretch of flight of at least 0.1 s, landing.
  EXPECT_GT(t_to, 1.3);
  EXPECT_GT(t_land, t_to);
  EXPECT_GE(flight_steps * sim->timeStep(), 0.1);
  // The flight is ballistic: the CoM rises v_to^2 / 2g above its take-off height (1 %).
  EXPECT_NEAR((apex - z_to) / ballistic, 1.0, 1e-2);
  // A plausible height for this profile: the CoM travels ~0.2 m up in the 0.25 s extension
  // (smoothstep peak rate 1.875 x 0.2 / 0.25 = 1.5 m/s) and leaves the ground when the
  // profile decelerates faster than g, below that peak: v_to in [0.8, 1.6] m/s, a rise of
  // 0.05-0.15 m above standing (a sub-maximal squat jump; people reach 0.3-0.4 m).
  EXPECT_GT(vz_to, 0.8);
  EXPECT_LT(vz_to, 1.6);
  EXPECT_GT(rise, 0.05);
  EXPECT_LT(rise, 0.15);
  // No sinking in: the landing's peak, ~4 body weights on as few as two spheres of a foot,
  // presses them (f/k)^(1/p) ~ 12 mm deep: under 2 cm.
  EXPECT_LT(deepest, 2e-2);
#ifndef __SANITIZE_ADDRESS__
  // At rest, standing again: kinetic energy of the residual sway (as `stand`, docs/contact.md)
  // under 1 J, both feet loaded, the ground carrying the weight, the CoM back at standing height.
  EXPECT_LT(sim->kineticEnergy(), 1.0);
  const double weight = m.totalMass() * g;
  double fz = 0.0;
  for (const FootLoad& f : sim->footLoads()) {
    EXPECT_GT(f.force.z(), 0.2 * weight);
    fz += f.force.z();
  }
  EXPECT_NEAR(fz / weight, 1.0, 0.05);
  EXPECT_NEAR(sim->centerOfMass().z(), z_stand, 0.01);
#endif
}
