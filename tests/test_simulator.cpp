// Simulator: state, settings, stepping, outputs and checked setters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/algorithms/aba.hpp"
#include "core/human/human.hpp"

#include "core/algorithms/momentum.hpp"
#include "core/control/limits.hpp"
#include "core/multibody/sample_models.hpp"
#include "core/sim/simulator.hpp"
#include "tests/util.hpp"

// Counts operator new AND malloc (Eigen's dynamic temporaries come from malloc).
#include "tests/alloc_counter.hpp"

namespace {  // every test of this file (closed at its end)

using namespace anthrodyn;
using anthrodyn::test::relDiff;

namespace {

std::unique_ptr<Simulator> humanoidSim(unsigned seed = 1) {
  auto sim = std::make_unique<Simulator>(makeHumanoidTree());
  std::mt19937 rng(seed);
  const Model& m = sim->model();
  VecX q = m.randomConfiguration(rng);
  VecX v = test::randomVector(rng, m.nv, 1.0);
  sim->setState(q, v);
  return sim;
}

}  // namespace

TEST(Simulator, FreeFlightConservesMomentumAndEnergy) {
  auto sim = humanoidSim();
  sim->setGravity(Vec3::Zero());
  sim->setIntegrator(IntegratorType::RK4);
  sim->setTimeStep(1e-3);
  const Force h0 = sim->momentumWorld();
  const double E0 = sim->kineticEnergy();
  sim->step(500);
  const Force h1 = sim->momentumWorld();
  // No external force: the momentum is conserved exactly by the dynamics; RK4 at 1 ms
  // keeps it to truncation error well below 1e-8 relative on this smooth motion.
  EXPECT_LT((h1 - h0).norm() / h0.norm(), 1e-8);
  EXPECT_LT(std::abs(sim->kineticEnergy() - E0) / E0, 1e-6);
  EXPECT_NEAR(sim->time(), 0.5, 1e-12);
}

TEST(Simulator, FreeFallCentreOfMassIsParabolic) {
  auto sim = humanoidSim(2);
  const Vec3 c0 = sim->centerOfMass();
  Data d(sim->model());
  computeCenterOfMass(sim->model(), d, sim->q(), sim->v());
  const Vec3 vc0 = d.vcom;
  sim->step(300);
  const double T = sim->time();
  const Vec3 expect = c0 + vc0 * T + 0.5 * sim->model().gravity * T * T;
  // Only gravity acts: the CoM path is exactly parabolic; RK4 integrates it up to the
  // truncation error of the coupled joint motion (<< 1e-7 m here).
  EXPECT_LT((sim->centerOfMass() - expect).norm(), 1e-7);
}

TEST(Simulator, TorqueModeAppliesTorque) {
  auto sim = humanoidSim(3);
  const Model& m = sim->model();
  const int d = sim->dofIndex(m.dof_names[10]);
  sim->setControl(d, ControlMode::Torque, 5.0);
  const VecX q0 = sim->q(), v0 = sim->v();
  sim->step(1);
  EXPECT_EQ(sim->controlMode(d), ControlMode::Torque);
  EXPECT_EQ(sim->prescribedDofs(), 0);  // infinite limits, nothing prescribed
  // The applied generalized forces: 5 N m on DOF d, zero on every other (free) DOF.
  VecX applied = VecX::Zero(m.nv);
  applied[d] = 5.0;
  EXPECT_EQ(sim->jointTorques(), applied);
  // The achieved accelerations (of the step's first evaluation, at the start-of-step state)
  // satisfy the equations of motion with exactly these forces: RNEA(q0, v0, qdd) = applied.
  // RNEA's rounding scales with its largest inertial term, ~ |M| |qdd| (cond(M) ~ 1e6 here).
  Data data(m);
  const VecX tau = rnea(m, data, q0, v0, sim->acceleration());
  const double scale = std::max(1.0, rnea(m, data, q0, VecX::Zero(m.nv), sim->acceleration()).cwiseAbs().maxCoeff());
  EXPECT_LT((tau - applied).cwiseAbs().maxCoeff(), 1e-10 * scale) << "scale " << scale;
}

TEST(Simulator, ExternalForceChangesMomentumAtTheGivenRate) {
  auto sim = humanoidSim(4);
  sim->setGravity(Vec3::Zero());
  const Vec3 F(3.0, -2.0, 1.0);
  sim->setExternalForce(5, Vec3(0.1, 0.0, 0.05), F);
  const Force h0 = sim->momentumWorld();
  sim->step(200);
  const Force h1 = sim->momentumWorld();
  // dp/dt = F exactly for a constant world force.
  EXPECT_LT((linear(h1) - linear(h0) - F * sim->time()).norm(), 1e-9 * (1.0 + linear(h0).norm()));
  sim->clearExternalForces();
  const Force h2 = sim->momentumWorld();
  sim->step(10);
  EXPECT_LT((sim->momentumWorld() - h2).norm() / h2.norm(), 1e-9);
}

TEST(Simulator, BodyPosesAreUnitQuaternions) {
  auto sim = humanoidSim(5);
  std::vector<double> poses(7 * sim->model().nbodies());
  sim->bodyPoses(poses.data());
  for (int i = 0; i < sim->model().nbodies(); ++i) {
    const double n = std::sqrt(poses[7 * i + 3] * poses[7 * i + 3] + poses[7 * i + 4] * poses[7 * i + 4] +
                               poses[7 * i + 5] * poses[7 * i + 5] + poses[7 * i + 6] * poses[7 * i + 6]);
    EXPECT_NEAR(n, 1.0, 1e-12);
  }
}

TEST(Simulator, SummaryEqualsTheSingleGettersWithoutAllocating) {
  auto sim = humanoidSim(6);
  const Model& m = sim->model();
  sim->setControl(m.idx_v[3], ControlMode::Torque, 4.0);
  sim->setExternalForce(2, Vec3(0.1, 0, 0), Vec3(0, 5, 0));
  sim->step(7);
  std::vector<double> poses(7 * m.nbodies()), expected(7 * m.nbodies());
  StateSummary s;
  sim->summary(s);  // warm-up; without poses
  const Counts n = countAllocations([&] { sim->summary(s, poses.data()); });
  EXPECT_EQ(n.news, 0);
  EXPECT_EQ(n.mallocs, 0);
  // the same functions on the same kinematics pass: the same numbers, exactly
  EXPECT_EQ(s.kinetic, sim->kineticEnergy());
  EXPECT_EQ(s.potential, sim->potentialEnergy());
  for (int k = 0; k < 6; ++k) EXPECT_EQ(s.momentum[k], sim->momentumWorld()[k]) << k;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(s.angular_momentum_com[k], sim->angularMomentumCom()[k]) << k;
    EXPECT_EQ(s.com[k], sim->centerOfMass()[k]) << k;
  }
  // the poses to rounding: bodyPoses runs positions-only kinematics, summary the pass with
  // velocities, whose per-axis rotations are shared (Joint::calc, core/multibody/joint.hpp)
  sim->bodyPoses(expected.data());
  for (size_t k = 0; k < poses.size(); ++k) EXPECT_NEAR(poses[k], expected[k], 1e-14) << k;
  EXPECT_GT(s.kinetic, 0.0);
  EXPECT_GT(s.angular_momentum_com.norm(), 0.0);
}

TEST(Simulator, ResetRestoresTheSetState) {
  auto sim = humanoidSim(6);
  const VecX q0 = sim->q(), v0 = sim->v();
  sim->step(20);
  EXPECT_GT(relDiff(sim->q(), q0), 1e-6);
  sim->reset();
  EXPECT_EQ(sim->q(), q0);
  EXPECT_EQ(sim->v(), v0);
  EXPECT_EQ(sim->time(), 0.0);
  EXPECT_EQ(sim->acceleration().norm(), 0.0);  // outputs describe the new state at rest
}

TEST(Simulator, CheckedSetters) {
  auto sim = humanoidSim(7);
  const int nv = sim->model().nv;
  EXPECT_THROW(sim->setTimeStep(0.0), std::invalid_argument);
  EXPECT_THROW(sim->setTimeStep(0.2), std::invalid_argument);
  EXPECT_THROW(sim->setTimeStep(std::nan("")), std::invalid_argument);
  EXPECT_THROW(sim->setControl(-1, ControlMode::Torque, 1.0), std::invalid_argument);
  EXPECT_THROW(sim->setControl(nv, ControlMode::Torque, 1.0), std::invalid_argument);
  EXPECT_THROW(sim->setControl(7, ControlMode::Torque, std::nan("")), std::invalid_argument);
  EXPECT_THROW(sim->setControl(7, ControlMode::Torque, INFINITY), std::invalid_argument);
  EXPECT_THROW(sim->setControl(0, ControlMode::Locked), std::invalid_argument);  // free-joint DOF
  EXPECT_THROW(sim->setControl(2, ControlMode::Angle, 0.3), std::invalid_argument);
  EXPECT_THROW(sim->dofIndex("no_such_dof"), std::invalid_argument);
  EXPECT_THROW(sim->setExternalForce(-1, Vec3::Zero(), Vec3::UnitX()), std::invalid_argument);
  EXPECT_THROW(sim->setExternalForce(0, Vec3::Zero(), Vec3(NAN, 0, 0)), std::invalid_argument);
  EXPECT_THROW(sim->setGravity(Vec3(0, 0, NAN)), std::invalid_argument);
  EXPECT_THROW(sim->step(-1), std::invalid_argument);
  VecX q = sim->q();
  q[3] = 2.0;  // non-unit quaternion
  EXPECT_THROW(sim->setState(q, sim->v()), std::invalid_argument);
  EXPECT_THROW(sim->setState(sim->q(), VecX::Zero(nv + 1)), std::invalid_argument);
  try {
    sim->setControl(nv + 3, ControlMode::Torque, 1.0);
    ADD_FAILURE() << "setControl(nv + 3) did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("must be in [0, " + std::to_string(nv - 1) + "]"), std::string::npos);
  }
  EXPECT_EQ(controlModeFromName("angle"), ControlMode::Angle);
  EXPECT_THROW(controlModeFromName("wobble"), std::invalid_argument);
  EXPECT_EQ(algorithmFromName("aba"), Algorithm::ABA);
  EXPECT_THROW(algorithmFromName("magic"), std::invalid_argument);
}

TEST(Simulator, NonFiniteStateStopsTheStepAndKeepsTheLastGoodState) {
  auto sim = humanoidSim(8);
  sim->step(3);
  const VecX q = sim->q(), v = sim->v();
  // A torque of 1e308 overflows the accelerations to inf: the step must refuse.
  sim->setControl(10, ControlMode::Torque, 1e308);
  sim->setControl(11, ControlMode::Torque, -1e308);
  try {
    sim->step(1);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
    EXPECT_NE(msg.find("DOF \""), std::string::npos) << msg;
  }
  EXPECT_EQ(sim->q(), q);
  EXPECT_EQ(sim->v(), v);
}

// A step whose integration overflows (finite accelerations, a coordinate pushed past the
// largest double) must fail and leave the state it started from, both when the step integrates the
// state in place (nothing welded) and when it integrates the reduced copy (a DOF locked), with
// either integrator. A slider (no velocity products: its huge velocity gives finite
// accelerations) carries a pendulum.
TEST(Simulator, AnOverflowingIntegrationKeepsTheStartState) {
  Model m;
  const Inertia I = Inertia::fromMassComInertia(0.5, Vec3(0.0, 0.0, -0.3), 0.05 * Mat3::Identity());
  const int slider = m.addBody(-1, Joint::prismatic(Vec3::UnitZ()), Transform(), I, "slider", "slide");
  m.addBody(slider, Joint::revolute(Vec3::UnitX()), Transform(), I, "pendulum", "swing");
  for (bool lock : {false, true})
    for (IntegratorType it : {IntegratorType::SemiImplicitEuler, IntegratorType::RK4}) {
      const std::string what = std::string(lock ? "reduced copy, " : "in place, ") + integratorName(it);
      Simulator sim(m);
      sim.setIntegrator(it);
      if (lock) sim.setControl(1, ControlMode::Locked, 0.0);
      VecX q(2), v(2);
      q << 1.797e308, 0.0;
      v << 1e308, 0.0;
      sim.setState(q, v);
      const VecX q0 = sim.q(), v0 = sim.v();
      try {
        sim.step(1);
        ADD_FAILURE() << what << ": expected std::runtime_error";
      } catch (const std::runtime_error& e) {
        // (Euler: the integration; RK4 already evaluates a stage at the overflowed position)
        EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << what << ": " << e.what();
      }
      EXPECT_EQ(sim.q(), q0) << what;
      EXPECT_EQ(sim.v(), v0) << what;
      EXPECT_EQ(sim.time(), 0.0) << what;
    }
}

// ---- control ------------------------------------------------------------------------

namespace {

std::vector<int> randomDofs(std::mt19937& rng, int lo, int hi, int m) {
  std::vector<int> d;
  for (int k = lo; k < hi; ++k) d.push_back(k);
  std::shuffle(d.begin(), d.end(), rng);
  d.resize(m);
  return d;
}

}  // namespace

TEST(SimulatorControl, PrescribedAccelerationsAreAchievedByEverySolver) {
  std::mt19937 rng(31);
  for (int m : {1, 5, 20, 33, 39}) {
    const auto dofs = randomDofs(rng, 0, 39, m);
    VecX ref;
    for (int variant = 0; variant < 4; ++variant) {
      auto sim = humanoidSim(32 + m);
      sim->setLimitsEnabled(false);
      if (variant & 1) sim->setAccelerationSolver(AccelerationSolver::TestForce);
      if (variant & 2) sim->setAlgorithm(Algorithm::Lagrange);
      std::mt19937 r2(m);
      for (int d : dofs) sim->setControl(d, ControlMode::Acceleration, std::uniform_real_distribution<double>(-3, 3)(r2));
      const VecX q0 = sim->q(), v0 = sim->v();
      sim->step(1);
      EXPECT_EQ(sim->prescribedDofs(), m);
      for (int d : dofs) EXPECT_NEAR(sim->acceleration()[d], sim->controlTarget(d), 1e-12);
      // Check "achieved" independently: forward dynamics of the full model with the
      // reported torques at the start-of-step state reproduces the targets. Rounding
      // scales with the largest acceleration (cond(M) ~ 1e6 on the humanoid).
      Data d(sim->model());
      const VecX a = aba(sim->model(), d, q0, v0, sim->jointTorques());
      const double scale = std::max(1.0, a.cwiseAbs().maxCoeff());
      for (int k : dofs) EXPECT_NEAR(a[k], sim->controlTarget(k), 1e-9 * scale) << "variant " << variant;
      // Every solver and algorithm gives the same motion and torques (1e-9 relative).
      if (variant == 0) ref = sim->jointTorques();
      else EXPECT_LT(relDiff(sim->jointTorques(), ref), 1e-9) << "variant " << variant << " m " << m;
    }
  }
}

TEST(SimulatorControl, AllJointDofsPrescribedTorquesEqualRnea) {
  auto sim = humanoidSim(40);
  sim->setLimitsEnabled(false);
  for (int d = 6; d < 39; ++d) sim->setControl(d, ControlMode::Acceleration, 0.1 * (d - 20));
  const VecX q0 = sim->q(), v0 = sim->v();
  sim->step(1);
  Data d(sim->model());
  const VecX tau = rnea(sim->model(), d, q0, v0, sim->acceleration());
  EXPECT_LT(relDiff(sim->jointTorques(), tau), 1e-9);
  // The internal forces: the whole spatial force every joint transmits (not only its
  // S^T f component, the joint torque) is RNEA's Data::f at the start-of-step state and
  // the step's accelerations, including the free root's (which carries no force: f_0 = 0
  // up to rounding, so the scale is the largest joint force).
  const Model& m = sim->model();
  double fmax = 1.0;
  for (int i = 0; i < m.nbodies(); ++i) fmax = std::max(fmax, d.f[i].norm());
  for (int i = 0; i < m.nbodies(); ++i)
    EXPECT_LT((sim->jointForces()[i] - d.f[i]).norm(), 1e-9 * fmax) << m.body_names[i];
  EXPECT_LT(d.f[0].norm(), 1e-9 * fmax);
}

TEST(SimulatorControl, LockedDofsDoNotMoveFor10Seconds) {
  auto sim = humanoidSim(41);
  const Model& m = sim->model();
  // Elbow (whole revolute), the middle axis of a shoulder (partly locked Euler joint),
  // the first axis of a wrist (universal) and a whole hip (all three axes).
  std::vector<int> locked = {m.dof_body.size() > 0 ? 0 : 0};
  locked.clear();
  for (int b : {5, 4, 6, 10}) {
    const int k0 = m.idx_v[b], n = m.joints[b].nv;
    if (b == 4) locked.push_back(k0 + 1);
    else if (b == 6) locked.push_back(k0);
    else for (int k = 0; k < n; ++k) locked.push_back(k0 + k);
  }
  VecX qlock(locked.size());
  for (size_t j = 0; j < locked.size(); ++j) {
    sim->setControl(locked[j], ControlMode::Locked);
    qlock[j] = sim->q()[m.qIndexOfDof(locked[j])];
  }
  EXPECT_EQ(sim->activeDofs(), m.nv - static_cast<int>(locked.size()));
  // docs/control.md: the locked elbow (5) and the fully locked shoulder (10) are welds,
  // their bodies merged into the parents (-2); the shoulder with its middle axis locked (4)
  // becomes its two outer axes through one massless link (+1); the wrist with its first
  // axis locked (6) becomes one revolute joint (+0).
  EXPECT_EQ(sim->activeBodies(), m.nbodies() - 1);
  sim->setLimitsEnabled(false);
  sim->step(10000);  // 10 s at 1 ms, gravity on, tumbling
  for (size_t j = 0; j < locked.size(); ++j) {
    EXPECT_NEAR(sim->q()[m.qIndexOfDof(locked[j])], qlock[j], 1e-12 * (1.0 + std::abs(qlock[j])));
    EXPECT_EQ(sim->v()[locked[j]], 0.0);
  }
}

TEST(SimulatorControl, ReducedModelEqualsPrescribedZeroAcceleration) {
  // Locking (reduced model, welds folded) and prescribing zero acceleration at zero
  // velocity are the same physics: the trajectories agree to integration rounding.
  auto a = humanoidSim(42), b = humanoidSim(42), c = humanoidSim(42);
  const Model& m = a->model();
  // Euler middle axis (two revolutes through a massless link), a whole revolute, a
  // universal's first axis, a whole Euler joint, an Euler's last axis (universal + fixed
  // rotation), an Euler's first axis (rotation folded into the placement + universal).
  const std::vector<int> dofs = {m.idx_v[4] + 1, m.idx_v[5], m.idx_v[6], m.idx_v[10], m.idx_v[10] + 1,
                                 m.idx_v[10] + 2, m.idx_v[2] + 2, m.idx_v[7]};
  for (int d : dofs) a->setControl(d, ControlMode::Locked);
  VecX v = a->v();  // the lock impulse changed the velocities: start b and c from them
  b->setState(a->q(), v);
  c->setState(a->q(), v);
  c->setAlgorithm(Algorithm::Lagrange);  // Lagrange keeps partly locked joints whole
  for (int d : dofs) {
    b->setControl(d, ControlMode::Acceleration, 0.0);
    c->setControl(d, ControlMode::Locked);
  }
  for (auto* s : {a.get(), b.get(), c.get()}) {
    s->setLimitsEnabled(false);
    s->step(200);
  }
  EXPECT_LT(a->activeBodies(), m.nbodies());
  EXPECT_LT(relDiff(a->q(), b->q()), 1e-9);
  EXPECT_LT(relDiff(a->v(), b->v()), 1e-9);
  EXPECT_LT(relDiff(a->q(), c->q()), 1e-9);
  EXPECT_LT(relDiff(a->jointTorques(), b->jointTorques()), 1e-8);
}

// docs/control.md: an external force on a body that a lock merges into its parent moves to
// the host body. A force at a point of the forearm with the elbow locked (the forearm is
// welded into the upper arm): the reduced model must move as the full model with the
// elbow held by a prescribed zero acceleration, where the force acts on the forearm itself.
TEST(SimulatorControl, ExternalForceOnAWeldedBodyActsThroughItsHost) {
  auto a = humanoidSim(49), b = humanoidSim(49), c = humanoidSim(49);
  const Model& m = a->model();
  const int forearm = m.bodyIndex("r_forearm"), elbow = m.idx_v[forearm];
  ASSERT_EQ(m.joints[forearm].nv, 1);
  a->setControl(elbow, ControlMode::Locked);
  b->setState(a->q(), a->v());  // the lock impulse changed the velocities: start from them
  c->setState(a->q(), a->v());
  b->setControl(elbow, ControlMode::Acceleration, 0.0);
  c->setControl(elbow, ControlMode::Locked);
  EXPECT_EQ(a->activeBodies(), m.nbodies() - 1);  // the forearm is merged away
  const Vec3 p(0.02, -0.03, -0.2), F(30.0, -20.0, 40.0);  // forearm coordinates; world [N]
  const Vec3 p0 = linear(a->momentumWorld());
  for (Simulator* s : {a.get(), b.get()}) s->setExternalForce(forearm, p, F);
  for (Simulator* s : {a.get(), b.get(), c.get()}) {
    s->setLimitsEnabled(false);
    s->setGravity(Vec3::Zero());  // the external force is then the body's only one
    s->step(200);
  }
  // Same physics, two recursions (welded vs prescribed): agreement to rounding.
  EXPECT_LT(relDiff(a->q(), b->q()), 1e-9);
  EXPECT_LT(relDiff(a->v(), b->v()), 1e-9);
  // The force acted, in full: Newton for the whole body, dp/dt = F (gravity off) ...
  const double T = a->time();
  const Vec3 dp = linear(a->momentumWorld()) - p0 - F * T;
  // (RK4 truncation: the momentum is a nonlinear function of (q, v); measured 1.6e-7 N s
  // against F T = 2.2 N s; a dropped or halved force is off by >= 1 N s.)
  EXPECT_LT(dp.norm(), 1e-8 * (p0.norm() + F.norm() * T));
  // ... and it changes the motion (without it the run differs by far more than rounding).
  EXPECT_GT(relDiff(a->q(), c->q()), 1e-3);
}

TEST(SimulatorControl, LockThenUnlockIsContinuousAndConservesMomentum) {
  auto sim = humanoidSim(43);
  sim->setGravity(Vec3::Zero());
  sim->setLimitsEnabled(false);
  const Model& m = sim->model();
  const int elbow = m.idx_v[5], shoulder = m.idx_v[4] + 2;
  sim->step(50);
  const VecX q0 = sim->q();
  const Force h0 = sim->momentumWorld();
  sim->setControl(elbow, ControlMode::Locked);
  sim->setControl(shoulder, ControlMode::Locked);
  // Locking is a plastic internal impact: positions unchanged, momentum unchanged.
  EXPECT_EQ(sim->q(), q0);
  EXPECT_EQ(sim->v()[elbow], 0.0);
  EXPECT_LT((sim->momentumWorld() - h0).norm(), 1e-9 * h0.norm());
  sim->step(100);
  const VecX q1 = sim->q(), v1 = sim->v();
  const double th = q1[m.qIndexOfDof(elbow)];
  sim->setControl(elbow, ControlMode::Free);
  sim->setControl(shoulder, ControlMode::Torque, 0.0);
  // Unlocking restores the DOF where it was, at rest; nothing else changes.
  EXPECT_EQ(sim->q(), q1);
  EXPECT_EQ(sim->v(), v1);
  sim->step(1);
  EXPECT_LT(std::abs(sim->q()[m.qIndexOfDof(elbow)] - th), 1e-3);
  EXPECT_GT(std::abs(sim->v()[elbow]), 0.0);  // free to move again
  EXPECT_EQ(sim->activeDofs(), m.nv);
  EXPECT_LT((sim->momentumWorld() - h0).norm(), 1e-8 * h0.norm());
}

TEST(SimulatorControl, VelocityTargetFollowsFirstOrderLaw) {
  auto sim = humanoidSim(44);
  sim->setLimitsEnabled(false);
  const int d = sim->model().idx_v[5];
  const double v0 = sim->v()[d], vt = 2.0, T = 0.05;
  sim->setTrackingTimeConstant(T);
  sim->setControl(d, ControlMode::Velocity, vt);
  for (int k = 1; k <= 100; ++k) {
    sim->step(1);
    // v(t) = v* + (v0 - v*) e^{-t/T}; RK4 at dt/T = 0.02 -> relative error ~ 1e-8.
    EXPECT_NEAR(sim->v()[d], vt + (v0 - vt) * std::exp(-sim->time() / T), 1e-7 * std::abs(v0 - vt));
  }
}

TEST(SimulatorControl, AngleTargetFollowsCriticallyDampedLaw) {
  auto sim = humanoidSim(45);
  sim->setLimitsEnabled(false);
  const Model& m = sim->model();
  const int d = m.idx_v[11];  // knee-like revolute
  VecX v = sim->v();
  v[d] = 0.0;
  sim->setState(sim->q(), v);
  const int qi = m.qIndexOfDof(d);
  const double e0 = sim->q()[qi] - 0.7, T = 0.05;
  sim->setTrackingTimeConstant(T);
  sim->setControl(d, ControlMode::Angle, 0.7);
  for (int k = 1; k <= 300; ++k) {
    sim->step(1);
    const double t = sim->time();
    // e(t) = e0 (1 + t/T) e^{-t/T} from rest (double pole at -1/T).
    EXPECT_NEAR(sim->q()[qi] - 0.7, e0 * (1.0 + t / T) * std::exp(-t / T), 1e-7 * std::abs(e0));
  }
}

TEST(SimulatorControl, AngleTrajectoryIsTrackedFromAnOnTrajectoryStart) {
  auto sim = humanoidSim(46);
  sim->setLimitsEnabled(false);
  const Model& m = sim->model();
  const int d = m.idx_v[8];
  const int qi = m.qIndexOfDof(d);
  auto f = [](double t) { return 0.5 + 0.4 * std::sin(3.0 * t); };
  VecX q = sim->q(), v = sim->v();
  q[qi] = f(0.0);
  v[d] = 1.2;  // f'(0)
  sim->setState(q, v);
  sim->setAngleTrajectory(d, f);
  double err = 0.0;
  for (int k = 0; k < 1000; ++k) {
    sim->step(1);
    err = std::max(err, std::abs(sim->q()[qi] - f(sim->time())));
  }
  // Feed-forward from central differences (h = 1e-4 s: error ~ 1e-8 rad/s^2) and RK4
  // keep the tracking error at the 1e-8 rad level.
  EXPECT_LT(err, 1e-7);
  EXPECT_NEAR(sim->controlTarget(d), f(sim->time()), 1e-15);
}

TEST(SimulatorControl, LimitsAreNeverExceededBeyondTheDocumentedTolerance) {
  for (IntegratorType it : {IntegratorType::RK4, IntegratorType::SemiImplicitEuler}) {
    Model model = makeHumanoidTree();
    for (int d = 6; d < model.nv; ++d)
      if (model.dofHasCoordinate(d)) model.setLimits(d, -0.3, 0.3);
    Simulator sim(std::move(model));
    const Model& m = sim.model();
    std::mt19937 rng(47);
    VecX v = test::randomVector(rng, m.nv, 4.0);  // fast joints drive into the stops
    sim.setState(m.neutral(), v);
    sim.setIntegrator(it);
    for (int d = 6; d < m.nv; d += 4) sim.setControl(d, ControlMode::Torque, 20.0);
    const double dt = sim.timeStep();
    // Per DOF and per excursion beyond a bound (docs/control.md): overshoot <= 2 dt |v| +
    // dt^2 |a| with v the DOF's own speed at its stop -- its speed at the last step inside
    // the range, or during the excursion if larger -- and a its acceleration at the last
    // step inside (before the limit engages it moves freely for up to one step), plus the
    // creep slack 1e-9 + 2 dt 1e-6.
    std::vector<double> v_stop(m.nv, 0.0), a_stop(m.nv, 0.0), peak(m.nv, 0.0), v_prev(m.nv, 0.0);
    std::vector<char> outside(m.nv, 0);
    int engaged = 0, excursions = 0, violations = 0;
    double worst_ratio = 0.0;  // overshoot / bound (without the slack) over all excursions
    auto close = [&](int d) {
      ++excursions;
      const double bound = 2.0 * dt * v_stop[d] + dt * dt * a_stop[d] + kLimitSlackQ + 2.0 * dt * kLimitSlackV;
      if (peak[d] > bound) {
        ++violations;
        ADD_FAILURE() << integratorName(it) << " " << m.dof_names[d] << ": overshoot " << peak[d] << " > " << bound
                      << " (speed at the stop " << v_stop[d] << ", acceleration " << a_stop[d] << ")";
      }
      if (v_stop[d] > 0.1) worst_ratio = std::max(worst_ratio, peak[d] / (2.0 * dt * v_stop[d] + dt * dt * a_stop[d]));
      outside[d] = 0;
    };
    for (int k = 0; k < 2000; ++k) {
      sim.step(1);
      for (int d = 6; d < m.nv; ++d) {
        const double x = sim.q()[m.qIndexOfDof(d)], vd = std::abs(sim.v()[d]);
        const double over = std::max(x - m.upper[d], m.lower[d] - x);
        if (over > 0.0) {
          if (!outside[d]) {
            outside[d] = 1;
            v_stop[d] = v_prev[d];
            a_stop[d] = std::abs(sim.acceleration()[d]);  // at the start of this (crossing) step
            peak[d] = 0.0;
          }
          v_stop[d] = std::max(v_stop[d], vd);
          peak[d] = std::max(peak[d], over);
        } else if (outside[d]) {
          close(d);
        }
        v_prev[d] = vd;
      }
      engaged += sim.prescribedDofs() > 0;
    }
    for (int d = 6; d < m.nv; ++d)
      if (outside[d]) close(d);
    EXPECT_EQ(violations, 0) << integratorName(it);
    std::printf("%s: %d excursions, worst overshoot / (2 dt v_stop + dt^2 a_stop) = %.3f\n", integratorName(it), excursions,
                worst_ratio);
    // The stops are really hit: many excursions, limits active (prescribed) in many steps.
    EXPECT_GT(excursions, 20) << integratorName(it);
    EXPECT_GT(engaged, 100) << integratorName(it);
  }
}

// A limit only pushes (docs/control.md): a DOF held at its stop by a torque into it leaves
// the stop as soon as the torque pulls it away, and from then on moves exactly as without
// the limit. A limit that stuck once touched would keep the DOF at its bound. RK4 only:
// under semi-implicit Euler a DOF pushed into its stop does not come to rest there but
// re-crosses it by ~dt^2 tau / I each time the law has brought it back (a limit cycle of
// ~1e-4 rad here), so "held at rest" has no sharp value to check.
TEST(SimulatorControl, ALimitReleasesWhenATorquePullsTheDofOffItsStop) {
  for (IntegratorType it : {IntegratorType::RK4}) {
    Model model = makeHumanoidTree();
    const int elbow = model.idx_v[5];
    model.setLimits(elbow, -1.0, 0.3);
    Simulator sim(model);
    sim.setIntegrator(it);
    sim.setGravity(Vec3::Zero());
    const int qe = model.qIndexOfDof(elbow);
    sim.setControl(elbow, ControlMode::Torque, 2.0);  // into the upper stop
    sim.step(300);
    // Held at the stop: within the documented tolerance of the bound, nearly at rest.
    EXPECT_NEAR(sim.q()[qe], 0.3, 1e-6) << integratorName(it);
    EXPECT_LT(std::abs(sim.v()[elbow]), 1e-3) << integratorName(it);
    EXPECT_GE(sim.prescribedDofs(), 1) << integratorName(it);
    EXPECT_LT(sim.jointTorques()[elbow], 2.0) << integratorName(it);  // the stop pushes back
    // Pull it off: from here the limit must not act, so the motion equals that of the same
    // state and torque with limits disabled (to rounding).
    sim.setControl(elbow, ControlMode::Torque, -2.0);
    Simulator free(model);
    free.setIntegrator(it);
    free.setGravity(Vec3::Zero());
    free.setState(sim.q(), sim.v());
    free.setLimitsEnabled(false);
    free.setControl(elbow, ControlMode::Torque, -2.0);
    int still_engaged = 0;
    for (int k = 0; k < 100; ++k) {
      sim.step(1);
      free.step(1);
      still_engaged += sim.prescribedDofs() > 0;
    }
    EXPECT_EQ(still_engaged, 0) << integratorName(it);
    EXPECT_LT(sim.q()[qe], 0.3 - 0.05) << integratorName(it);  // it left the stop ...
    EXPECT_LT(sim.v()[elbow], -0.1) << integratorName(it);
    EXPECT_LT(relDiff(sim.q(), free.q()), 1e-9) << integratorName(it);  // ... as if there were none
    EXPECT_LT(relDiff(sim.v(), free.v()), 1e-9) << integratorName(it);
  }
}

// A DOF resting exactly at its bound (the neutral human's knees and elbows) must not
// engage its limit on rounding noise: that engaged, found the constraint torque pulling
// at the 1e-16 level, released and re-solved -- two dynamics solves on every step of a
// free-falling human. With the documented slack (docs/control.md) no limit engages and
// the joints stay at their bounds to the slack.
TEST(SimulatorControl, DofsRestingAtABoundDoNotEngageTheirLimitOnRounding) {
  for (IntegratorType it : {IntegratorType::RK4, IntegratorType::SemiImplicitEuler}) {
    Simulator sim(buildScene(std::vector<HumanParams>(3)));
    const Model& m = sim.model();
    std::vector<int> at_bound;
    const VecX q0 = m.neutral();
    for (int d = 0; d < m.nv; ++d)
      if (m.dofHasCoordinate(d) && (q0[m.qIndexOfDof(d)] == m.lower[d] || q0[m.qIndexOfDof(d)] == m.upper[d]))
        at_bound.push_back(d);
    ASSERT_FALSE(at_bound.empty());  // the case under test exists
    // Start each of them 1e-12 beyond its bound, at rest: rounding-level creep. Without
    // the slack every one of them would be prescribed from the first step on.
    VecX qs = q0;
    for (int d : at_bound) qs[m.qIndexOfDof(d)] += q0[m.qIndexOfDof(d)] == m.lower[d] ? -1e-12 : 1e-12;
    sim.setIntegrator(it);
    sim.setGravity(Vec3(0, 0, -9.81));
    sim.setState(qs, VecX::Zero(m.nv));
    const int stages = it == IntegratorType::RK4 ? 4 : 1;
    int engaged = 0, extra_solves = 0;
    for (int k = 0; k < 500; ++k) {
      sim.step(1);
      engaged += sim.prescribedDofs();
      extra_solves += sim.dynamicsSolves() - stages;
    }
    EXPECT_EQ(engaged, 0) << integratorName(it);
    EXPECT_EQ(extra_solves, 0) << integratorName(it);
    for (int d : at_bound) {
      const double x = sim.q()[m.qIndexOfDof(d)];
      EXPECT_LE(std::max(x - m.upper[d], m.lower[d] - x), 1e-9) << m.dof_names[d];
    }
  }
}

TEST(SimulatorControl, BadControlInputsThrowWithAMessage) {
  auto sim = humanoidSim(48);
  auto expectMsg = [](auto&& f, const std::string& part) {
    try {
      f();
      ADD_FAILURE() << "expected std::invalid_argument containing " << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectMsg([&] { sim->setControl(99, ControlMode::Angle, 0.1); }, "must be in [0, 38]");
  expectMsg([&] { sim->setControl(10, ControlMode::Angle, NAN); }, "must be finite");
  expectMsg([&] { sim->setControl(3, ControlMode::Locked); }, "free joint");
  expectMsg([&] { sim->setAngleTrajectory(10, nullptr); }, "must not be empty");
  expectMsg([&] { sim->setAngleTrajectory(1, [](double) { return 0.0; }); }, "no angle coordinate");
  expectMsg([&] { sim->setTrackingTimeConstant(-1.0); }, "must be in (0, 10]");
  // A trajectory that turns NaN during the run stops the step with a runtime error. Step 1
  // (t in [0, 1] ms) reads the trajectory up to t + h = 1.1 ms (central differences, h =
  // 0.1 ms); step 2 reads 1.6 ms at its second stage and throws. The state must then be
  // exactly the one after step 1: a twin with a finite trajectory equal to it there.
  auto twin = humanoidSim(48);
  sim->setAngleTrajectory(10, [](double t) { return t > 0.0015 ? NAN : 0.0; });
  twin->setAngleTrajectory(10, [](double) { return 0.0; });
  EXPECT_THROW(sim->step(5), std::runtime_error);
  twin->step(1);
  EXPECT_EQ(sim->time(), twin->time());
  EXPECT_EQ(sim->q(), twin->q());
  EXPECT_EQ(sim->v(), twin->v());
  EXPECT_GT(relDiff(sim->q(), humanoidSim(48)->q()), 1e-6);  // step 1 moved it: the comparison is not vacuous
}

TEST(SimulatorControl, RandomTreeLocksEqualPrescribedZeroAcceleration) {
  // Every joint type (fixed, prismatic, spherical, free mid-tree...), random locks.
  std::mt19937 rng(60);
  for (int trial = 0; trial < 4; ++trial) {
    const Model model = makeRandomTree(rng, 14, trial % 2 == 0);
    Simulator a(model), b(model);
    const VecX q = model.randomConfiguration(rng);
    VecX v = test::randomVector(rng, model.nv, 0.5);
    std::vector<int> locked;
    for (int d = 0; d < model.nv; ++d)
      if (model.dofHasCoordinate(d) && rng() % 2) {
        locked.push_back(d);
        v[d] = 0.0;
      }
    a.setState(q, v);
    b.setState(q, v);
    for (int d : locked) {
      a.setControl(d, ControlMode::Locked);
      b.setControl(d, ControlMode::Acceleration, 0.0);
    }
    for (Simulator* s : {&a, &b}) {
      s->setLimitsEnabled(false);
      s->step(50);
    }
    EXPECT_EQ(a.activeDofs(), model.nv - static_cast<int>(locked.size()));
    // Same physics, different recursions: agreement to accumulated rounding.
    EXPECT_LT(relDiff(a.q(), b.q()), 1e-9) << "trial " << trial;
    EXPECT_LT(relDiff(a.v(), b.v()), 1e-9) << "trial " << trial;
  }
}

// ---- CRBA (dense) through the same stages ----------------------------------------------

namespace {

// A humanoid with limits and every kind of control, locks (a whole revolute, an Euler
// middle axis, an Euler last axis) and external forces (one on a merged body).
std::unique_ptr<Simulator> controlledHumanoid(Algorithm alg, AccelerationSolver solver) {
  Model model = makeHumanoidTree();
  for (int d = 6; d < model.nv; ++d)
    if (model.dofHasCoordinate(d)) model.setLimits(d, -0.6, 0.6);
  auto sim = std::make_unique<Simulator>(std::move(model));
  std::mt19937 rng(70);
  const Model& m = sim->model();
  sim->setState(m.randomConfiguration(rng), test::randomVector(rng, m.nv, 2.0));
  sim->setAlgorithm(alg);
  sim->setAccelerationSolver(solver);
  sim->setControl(m.idx_v[5], ControlMode::Locked);
  sim->setControl(m.idx_v[4] + 1, ControlMode::Locked);
  sim->setControl(m.idx_v[10] + 2, ControlMode::Locked);
  sim->setControl(m.idx_v[8], ControlMode::Angle, 0.4);
  sim->setAngleTrajectory(m.idx_v[11], [](double t) { return 0.3 * std::sin(3 * t); });
  sim->setControl(m.idx_v[7], ControlMode::Velocity, 0.5);
  sim->setControl(m.idx_v[1], ControlMode::Acceleration, 0.5);
  sim->setControl(m.idx_v[12] + 1, ControlMode::Torque, 30.0);
  sim->setExternalForce(2, Vec3(0.1, 0, 0), Vec3(0, 5, 0));
  sim->setExternalForce(5, Vec3(0.0, 0.1, 0), Vec3(1, 0, 2));
  return sim;
}

}  // namespace

// CRBA with prescribed DOFs is the dense partition of M (M_FF a_F = tau_F - b_F - M_FP a_P):
// a dense cross-check of hybrid ABA through every stage of the step, limits included.
TEST(SimulatorControl, CrbaAgreesWithAbaUnderControlsLocksAndLimits) {
  auto ref = controlledHumanoid(Algorithm::ABA, AccelerationSolver::Hybrid);
  ref->step(150);
  for (AccelerationSolver s : {AccelerationSolver::Hybrid, AccelerationSolver::TestForce}) {
    auto sim = controlledHumanoid(Algorithm::CRBA, s);
    EXPECT_EQ(sim->algorithm(), Algorithm::CRBA);
    int engaged = 0;
    for (int k = 0; k < 150; ++k) {
      sim->step(1);
      engaged += sim->prescribedDofs() > 5;  // 5 controls, more when limits engage
    }
    EXPECT_GT(engaged, 0) << "the limits were exercised";
    EXPECT_EQ(sim->activeBodies(), ref->activeBodies());
    EXPECT_LT(relDiff(sim->q(), ref->q()), 1e-9) << accelerationSolverName(s);
    EXPECT_LT(relDiff(sim->v(), ref->v()), 1e-9) << accelerationSolverName(s);
    EXPECT_LT(relDiff(sim->jointTorques(), ref->jointTorques()), 1e-8) << accelerationSolverName(s);
  }
}

// No allocation in Simulator::step (docs/control.md), counting operator new AND malloc
// (tests/alloc_counter.hpp): every Algorithm x AccelerationSolver x integrator on the
// controlled humanoid -- locks (a weld and partly locked joints), every control mode, an
// angle trajectory, external forces (one on a merged body) and finite limits that engage
// inside the counted steps.
TEST(SimulatorControl, StepDoesNotAllocate) {
  for (Algorithm alg : {Algorithm::ABA, Algorithm::CRBA, Algorithm::Lagrange})
    for (AccelerationSolver s : {AccelerationSolver::Hybrid, AccelerationSolver::TestForce})
      for (IntegratorType it : {IntegratorType::RK4, IntegratorType::SemiImplicitEuler}) {
        const std::string what = std::string(algorithmName(alg)) + " " + accelerationSolverName(s) + " " +
                                 integratorName(it);
        auto sim = controlledHumanoid(alg, s);
        sim->setIntegrator(it);
        // Warm-up (the rebuild after the locks, CRBA's dense matrices), and the number of
        // DOFs prescribed without limits (controls; with Lagrange also the kept locks).
        sim->setLimitsEnabled(false);
        sim->step(1);
        const int controls = sim->prescribedDofs();
        sim->setLimitsEnabled(true);
        sim->step(1);
        const int stages = it == IntegratorType::RK4 ? 4 : 1;
        int limit_steps = 0, resolves = 0;
        const Counts n = countAllocations([&] {
          for (int k = 0; k < 30; ++k) {
            sim->step(1);
            limit_steps += sim->prescribedDofs() > controls;
            resolves += sim->dynamicsSolves() - stages;
          }
        });
        EXPECT_EQ(n.news, 0) << what << ": operator new in step()";
        EXPECT_EQ(n.mallocs, 0) << what << ": malloc in step()";
        EXPECT_GT(limit_steps, 10) << what << ": limits must be active in the counted steps";
        std::printf("%s: limits active in %d of 30 steps, %d re-solves after a release\n", what.c_str(), limit_steps,
                    resolves);
      }
}

TEST(Simulator, SetAlgorithmThatCannotTakeTheModelChangesNothing) {
  Simulator sim(makeHumanoidTree(true));  // massless links: Lagrange refuses them
  sim.setAlgorithm(Algorithm::CRBA);
  EXPECT_THROW(sim.setAlgorithm(Algorithm::Lagrange), std::invalid_argument);
  EXPECT_EQ(sim.algorithm(), Algorithm::CRBA);
  sim.step(3);
  EXPECT_TRUE(sim.q().allFinite());
  EXPECT_EQ(sim.dynamicsSolves(), 4);
}

// The locking impulse is instantaneous: with gravity on, locking a moving DOF leaves the
// total momentum and the model's gravity exactly as they were.
TEST(SimulatorControl, LockingUnderGravityConservesMomentum) {
  for (Algorithm alg : {Algorithm::ABA, Algorithm::Lagrange}) {
    auto sim = humanoidSim(71);
    sim->setAlgorithm(alg);
    const Vec3 g = sim->model().gravity;
    const Force h0 = sim->momentumWorld();
    const int hip = sim->model().idx_v[7] + 1;
    ASSERT_NE(sim->v()[hip], 0.0);
    sim->setControl(hip, ControlMode::Locked);
    EXPECT_EQ(sim->v()[hip], 0.0);
    EXPECT_EQ(sim->model().gravity, g);
    EXPECT_LT((sim->momentumWorld() - h0).norm(), 1e-12 * h0.norm()) << algorithmName(alg);
  }
}

// While the controls do not depend on the state (free, torque, locked, acceleration modes) and
// the limits are off, a step reuses the last evaluation's targets (simulator.cpp evaluate).
// Every change of a control, and limits switched on and off, must show in the next step:
// each step's acceleration is that of a new Simulator given the same state and controls.
TEST(SimulatorControl, EveryStepSeesTheCurrentControls) {
  const Model human = buildHuman(HumanParams{});
  struct Command {
    int dof;
    ControlMode mode;
    double target;
  };
  std::vector<Command> commands;
  const int a = human.dofIndex("r_knee_flexion"), b = human.dofIndex("l_elbow_flexion"),
            c = human.dofIndex("r_hip_flexion");
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_GE(c, 0);
  ASSERT_TRUE(std::isfinite(human.upper[b]));
  Simulator sim(human);
  sim.setIntegrator(IntegratorType::SemiImplicitEuler);
  sim.setLimitsEnabled(false);
  VecX q = human.neutral(), v = VecX::Zero(human.nv);
  q[human.qIndexOfDof(b)] = human.upper[b] + 0.05;  // beyond its bound, moving on: a limit engages
  v[b] = 0.5;
  sim.setState(q, v);
  auto expectFreshAcceleration = [&](const char* what) {
    Simulator fresh(human);
    fresh.setIntegrator(IntegratorType::SemiImplicitEuler);
    fresh.setLimitsEnabled(sim.limitsEnabled());
    for (const Command& k : commands) fresh.setControl(k.dof, k.mode, k.target);
    fresh.setState(sim.q(), sim.v());
    fresh.step(1);
    sim.step(1);
    EXPECT_LT(relDiff(sim.acceleration(), fresh.acceleration()), 1e-10) << what;
  };
  auto command = [&](int dof, ControlMode mode, double target) {
    commands.push_back({dof, mode, target});
    sim.setControl(dof, mode, target);
  };
  expectFreshAcceleration("all free");
  command(a, ControlMode::Torque, 5.0);
  expectFreshAcceleration("torque 5");
  command(a, ControlMode::Torque, -3.0);
  expectFreshAcceleration("torque -3");
  command(c, ControlMode::Acceleration, 2.0);
  expectFreshAcceleration("acceleration 2");
  command(c, ControlMode::Acceleration, -1.0);
  expectFreshAcceleration("acceleration -1");
  command(c, ControlMode::Free, 0.0);
  expectFreshAcceleration("free again");
  command(c, ControlMode::Velocity, 0.5);
  expectFreshAcceleration("velocity");
  command(c, ControlMode::Torque, 1.0);
  expectFreshAcceleration("torque after velocity");
  sim.setLimitsEnabled(true);
  expectFreshAcceleration("limits on");
  EXPECT_GT(sim.prescribedDofs(), 0) << "the limit must be engaged";
  sim.setLimitsEnabled(false);
  expectFreshAcceleration("limits off again");
  EXPECT_EQ(sim.prescribedDofs(), 0);
}

}  // namespace
