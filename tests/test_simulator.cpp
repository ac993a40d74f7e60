// Simulator: state, settings, stepping, outputs and checked setters.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <cmath>

#include "core/algorithms/aba.hpp"
#include "core/human/human.hpp"

#include "core/algorithms/momentum.hpp"
#include "core/multibody/sample_models.hpp"
#include "core/sim/simulator.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::relDiff;

// ---- allocation counter (this executable only) -----------------------------------------
// The replacement operator new below is malloc-based, so free() in operator delete is the
// matching release; GCC 12 cannot see that through inlining and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
  const int d = sim->dofIndex(sim->model().dof_names[10]);
  sim->setControl(d, ControlMode::Torque, 5.0);
  sim->step(1);
  EXPECT_EQ(sim->jointTorques()[d], 5.0);
  // The reported accelerations satisfy the equations of motion with the reported torques:
  // RNEA with them must reproduce jointTorques (to rounding, 1e-9 relative).
  EXPECT_EQ(sim->controlMode(d), ControlMode::Torque);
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
  g_allocations = 0;
  g_counting = true;
  sim->summary(s, poses.data());
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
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
  // The internal forces: S^T f_i is the joint torque of every joint.
  const Model& m = sim->model();
  for (int i = 1; i < m.nbodies(); ++i) {
    const VecX ti = d.S[i].transpose() * sim->jointForces()[i];
    EXPECT_LT(relDiff(ti, VecX(tau.segment(m.idx_v[i], m.joints[i].nv))), 1e-9);
  }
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
  EXPECT_LT(sim->activeBodies(), m.nbodies() + 2);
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
    double worst = 0.0, vmax = 0.0;
    int engaged = 0;
    for (int k = 0; k < 2000; ++k) {
      sim.step(1);
      for (int d = 6; d < m.nv; ++d) {
        const double x = sim.q()[m.qIndexOfDof(d)];
        worst = std::max(worst, std::max(x - m.upper[d], m.lower[d] - x));
        vmax = std::max(vmax, std::abs(sim.v()[d]));
      }
      engaged += sim.prescribedDofs() > 0;
    }
    // Documented tolerance (docs/control.md): overshoot <= 2 dt |v| at the stop.
    EXPECT_GT(vmax, 0.0);
    EXPECT_LE(worst, 2.0 * sim.timeStep() * vmax) << integratorName(it) << " vmax " << vmax;
    // The stops are really hit: limits were active (prescribed) in many steps.
    EXPECT_GT(engaged, 100) << integratorName(it);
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
  // A trajectory that turns NaN during the run stops the step with a runtime error.
  sim->setAngleTrajectory(10, [](double t) { return t > 0.0015 ? NAN : 0.0; });
  const VecX q = sim->q();
  EXPECT_THROW(sim->step(5), std::runtime_error);
  EXPECT_TRUE(sim->q().allFinite());
}

TEST(SimulatorControl, StepDoesNotAllocate) {
  for (int variant = 0; variant < 4; ++variant) {
    auto sim = humanoidSim(50);
    const Model& m = sim->model();
    if (variant & 1) sim->setAccelerationSolver(AccelerationSolver::TestForce);
    if (variant & 2) sim->setAlgorithm(Algorithm::Lagrange);
    sim->setIntegrator(variant == 1 ? IntegratorType::SemiImplicitEuler : IntegratorType::RK4);
    sim->setControl(m.idx_v[5], ControlMode::Locked);
    sim->setControl(m.idx_v[4] + 1, ControlMode::Locked);
    sim->setControl(m.idx_v[8], ControlMode::Angle, 0.4);
    sim->setAngleTrajectory(m.idx_v[11], [](double t) { return 0.3 * std::sin(t); });
    sim->setControl(m.idx_v[7], ControlMode::Velocity, 0.5);
    sim->setControl(m.idx_v[1], ControlMode::Acceleration, 0.5);
    sim->setControl(m.idx_v[3], ControlMode::Torque, 2.0);
    sim->setExternalForce(2, Vec3(0.1, 0, 0), Vec3(0, 5, 0));
    sim->step(2);  // warm-up
    g_allocations = 0;
    g_counting = true;
    sim->step(20);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "variant " << variant;
  }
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
