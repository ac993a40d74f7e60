// Integrators against analytic mechanics: pendulum, torque-free rigid body, free-floating
// multibody conservation laws, and RK4's order of convergence on the Lie group.
#include <gtest/gtest.h>

#include <cmath>

#include "core/human/human.hpp"
#include "core/multibody/reduce.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::randomVector;
using anthrodyn::test::relDiff;

namespace {

using anthrodyn::test::kPi;

Inertia box(double m, const Vec3& dims, const Vec3& c = Vec3::Zero()) {
  const double a = dims.x(), b = dims.y(), e = dims.z();
  const Vec3 I = m / 12.0 * Vec3(b * b + e * e, a * a + e * e, a * a + b * b);
  return Inertia::fromMassComInertia(m, c, I.asDiagonal());
}

// One free rigid body, zero gravity. Principal moments (about x, y, z) for a 0.1 x 0.2 x
// 0.3 box: Iz < ... computed: Ix = m(0.04+0.09)/12, Iy = m(0.01+0.09)/12, Iz = m(0.01+0.04)/12,
// so x is the largest axis, y the intermediate, z the smallest.
Model freeBody() {
  Model m;
  m.gravity.setZero();
  m.addBody(-1, Joint::free(), Transform(), box(2.0, Vec3(0.1, 0.2, 0.3)), "body", "root");
  return m;
}

struct Sim {
  const Model& model;
  Data data;
  IntegratorWorkspace ws;
  VecX tau;
  explicit Sim(const Model& m) : model(m), data(m), ws(m), tau(VecX::Zero(m.nv)) {}
  void rk4(VecX& q, VecX& v, double dt) {
    stepRK4(model, ws, q, v, dt, [&](const VecX& qs, const VecX& vs, VecX& a) { a = aba(model, data, qs, vs, tau); });
  }
  void euler(VecX& q, VecX& v, double dt) {
    stepSemiImplicitEuler(model, ws, q, v, dt,
                          [&](const VecX& qs, const VecX& vs, VecX& a) { a = aba(model, data, qs, vs, tau); });
  }
};

}  // namespace

// Physical pendulum: a 1 kg box hanging 0.8 m below a revolute y axis. Small-angle period
// T = 2 pi sqrt(I_pivot / (m g l)). Amplitude 1e-3 rad: the finite-amplitude correction
// (1 + theta0^2/16) is 6e-8; RK4 at dt = 1 ms (omega dt = 3.5e-3) has phase error
// ~(omega dt)^4 ~ 1e-10; zero crossings are interpolated linearly where the motion is
// nearly linear (error O(dt^3)). So 1e-6 relative on the period measured over 5 periods.
TEST(Integrators, SmallAnglePendulumPeriod) {
  Model model;
  const double m = 1.0, l = 0.8, g = 9.81;
  const Inertia I = box(m, Vec3(0.05, 0.05, 0.1), Vec3(0, 0, -l));
  model.addBody(-1, Joint::revolute(Vec3::UnitY()), Transform(), I, "bob", "pivot");
  const double Ipivot = I.Ibar(1, 1);  // about the pivot's y axis
  const double T = 2 * kPi * std::sqrt(Ipivot / (m * g * l));
  Sim sim(model);
  VecX q(1), v(1);
  q << 1e-3;
  v << 0.0;
  const double dt = 1e-3;
  std::vector<double> crossings;  // downward zero crossings of q
  double t = 0.0;
  while (crossings.size() < 6 && t < 20 * T) {
    const double q0 = q[0];
    sim.rk4(q, v, dt);
    t += dt;
    if (q0 > 0.0 && q[0] <= 0.0) crossings.push_back(t - dt + dt * q0 / (q0 - q[0]));
  }
  ASSERT_EQ(crossings.size(), 6u);
  const double measured = (crossings.back() - crossings.front()) / 5.0;
  EXPECT_NEAR(measured / T, 1.0, 1e-6) << "T = " << T << " measured " << measured;
}

// Torque-free rigid body: the world angular momentum R I w is constant. 10^4 RK4 steps of
// dt = 1e-4 s (1 s of motion at |w| ~ 3 rad/s). Why this dt: RK4's truncation error per
// unit time is ~ (|w| dt)^4 |w| ~ 1e-13 here, so what is left is rounding of ~1e4 steps
// (~1e-14 |L| in random-walk growth) -- the 1e-12 bound then tests the integrator
// (quaternion exponential, dexpInv, ABA's gyroscopic term), not a lucky cancellation.
// At dt = 1e-3 the truncation error alone would be ~1e-9 and a 1e-12 bound dishonest.
TEST(Integrators, TorqueFreeBodyConservesWorldAngularMomentum) {
  const Model model = freeBody();
  Sim sim(model);
  VecX q = model.neutral(), v = VecX::Zero(6);
  v.head<3>() = Vec3(1.0, -2.0, 1.5);  // body-frame angular velocity, all axes excited
  v.tail<3>() = Vec3(0.3, 0.1, -0.2);
  computeMomentum(model, sim.data, q, v);
  const Force h0 = sim.data.h0;
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    sim.rk4(q, v, 1e-4);
    if (k % 100 == 99) {
      computeMomentum(model, sim.data, q, v);
      worst = std::max(worst, (sim.data.L_com - h0.head<3>()).norm() / h0.head<3>().norm());
    }
  }
  EXPECT_LT(worst, 1e-12);
  // Linear momentum too (no forces): same argument.
  EXPECT_LT((sim.data.h0.tail<3>() - h0.tail<3>()).norm() / h0.tail<3>().norm(), 1e-12);
}

// Dzhanibekov: spin about the intermediate principal axis (y here) with a 1e-4 rad/s
// perturbation flips over; spin about the largest axis (x) stays within a small cone.
TEST(Integrators, IntermediateAxisFlipsLargestAxisIsStable) {
  const Model model = freeBody();
  const double dt = 1e-3;
  auto simulate = [&](int axis, double& min_component, double& max_off_axis) {
    Sim sim(model);
    VecX q = model.neutral(), v = VecX::Zero(6);
    v[axis] = 5.0;
    v[(axis + 1) % 3] = 1e-4;
    v[(axis + 2) % 3] = 1e-4;
    min_component = 5.0;
    max_off_axis = 0.0;
    for (int k = 0; k < 20000; ++k) {  // 20 s: many flip periods at 5 rad/s
      sim.rk4(q, v, dt);
      min_component = std::min(min_component, v[axis]);
      max_off_axis = std::max(max_off_axis, std::hypot(v[(axis + 1) % 3], v[(axis + 2) % 3]));
    }
  };
  double min_c, max_off;
  simulate(1, min_c, max_off);  // intermediate
  EXPECT_LT(min_c, -4.9) << "spin about the intermediate axis must reverse";
  simulate(0, min_c, max_off);  // largest
  EXPECT_GT(min_c, 4.999) << "spin about the largest axis must stay";
  EXPECT_LT(max_off, 1e-3);
  simulate(2, min_c, max_off);  // smallest: also stable for a rigid body
  EXPECT_GT(min_c, 4.999);
}

// RK4 (Munthe-Kaas on the free joint's SE(3)) is 4th order: halving dt cuts the error at
// t = 1 s about 16x. Tumbling free body with gravity and an off-centre CoM (so rotation
// and translation couple). Reference: dt = 1/1280. Ratios must lie in [12, 20]; 2nd
// or 3rd order would give 4 or 8.
TEST(Integrators, Rk4IsFourthOrderOnTheFreeJoint) {
  Model model;
  model.addBody(-1, Joint::free(), Transform(), box(2.0, Vec3(0.1, 0.2, 0.3), Vec3(0.05, -0.02, 0.1)), "body", "root");
  model.addBody(0, Joint::spherical(), Transform::translation(Vec3(0, 0, 0.2)), box(0.5, Vec3(0.05, 0.1, 0.2)), "tip",
                "ball");
  const VecX q0 = [&] {
    std::mt19937 rng(3);
    return model.randomConfiguration(rng);
  }();
  VecX v0(model.nv);
  v0 << 2.0, -1.0, 3.0, 0.5, 0.2, -0.1, 1.0, 2.0, -1.5;
  auto run = [&](int steps) {
    Sim sim(model);
    VecX q = q0, v = v0;
    for (int k = 0; k < steps; ++k) sim.rk4(q, v, 1.0 / steps);
    return std::make_pair(q, v);
  };
  const auto ref = run(1280);
  std::vector<double> err;
  for (int steps : {20, 40, 80}) {
    const auto [q, v] = run(steps);
    VecX dq;
    model.difference(ref.first, q, dq);
    err.push_back(dq.norm() + (v - ref.second).norm());
  }
  for (int k = 0; k + 1 < static_cast<int>(err.size()); ++k) {
    const double ratio = err[k] / err[k + 1];
    EXPECT_GT(ratio, 12.0) << "dt halving " << k << ": errors " << err[k] << " -> " << err[k + 1];
    EXPECT_LT(ratio, 20.0) << "dt halving " << k;
  }
}

// Semi-implicit Euler is first order: halving dt halves the error (ratio in [1.6, 2.4]).
TEST(Integrators, SemiImplicitEulerIsFirstOrder) {
  const Model model = freeBody();
  VecX q0 = model.neutral(), v0(6);
  v0 << 1.0, -2.0, 1.5, 0.3, 0.1, -0.2;
  auto run = [&](int steps, bool rk4) {
    Sim sim(model);
    VecX q = q0, v = v0;
    for (int k = 0; k < steps; ++k) rk4 ? sim.rk4(q, v, 1.0 / steps) : sim.euler(q, v, 1.0 / steps);
    return std::make_pair(q, v);
  };
  const auto ref = run(2000, true);
  std::vector<double> err;
  for (int steps : {200, 400, 800}) {
    const auto [q, v] = run(steps, false);
    VecX dq;
    model.difference(ref.first, q, dq);
    err.push_back(dq.norm() + (v - ref.second).norm());
  }
  for (int k = 0; k + 1 < 3; ++k) {
    EXPECT_GT(err[k] / err[k + 1], 1.6);
    EXPECT_LT(err[k] / err[k + 1], 2.4);
  }
}

namespace {
// Internal joint torques only: springs and dampers on every actuated non-root DOF
// (functions of the state, so any integrator stage sees consistent forces). The free
// root gets no torque: nothing acts on the system from outside.
// Initial state: joint angles scaled to |q| <= 0.2 pi (Euler middle angles far from the
// +-90 deg gimbal lock, where S loses rank and accelerations blow up), rates <= 0.5 rad/s.
constexpr double kAngleScale = 0.2, kRateScale = 0.5;
VecX internalTorques(const Model& model, const VecX& q, const VecX& v) {
  // K = 0.5 N m/rad on a hand (I ~ 3.5e-3 kg m^2 about the wrist) is the fastest mode:
  // omega ~ 12 rad/s, omega dt ~ 0.012 at dt = 1 ms, RK4 local error ~ (omega dt)^5 / 120
  // ~ 2e-12. Stiffer springs (K = 2: omega dt ~ 0.024, 32x the local error) measurably
  // break the 1e-9 budget over 10^4 steps -- the bound tests the integrator, not luck.
  constexpr double K = 0.5, D = 0.05;
  VecX tau = -D * v;
  for (int dof = 0; dof < model.nv; ++dof) {
    const int iq = model.qIndexOfDof(dof);
    if (iq >= 0) tau[dof] -= K * q[iq];
  }
  tau.head<6>().setZero();
  return tau;
}
}  // namespace

// Free-floating humanoid (16 bodies, 39 DOF), zero gravity, internal torques only:
// linear and angular momentum are conserved; RK4 dt = 1 ms over 10 s. RK4 does not
// conserve these bilinear invariants exactly: their drift is its truncation error, so
// 1e-9 relative to the initial momentum holds only because the fastest internal mode is
// slow against dt (see internalTorques) -- a checked accuracy statement.
TEST(Integrators, FreeFloatingMultibodyConservesMomentum) {
  Model model = makeHumanoidTree();
  ASSERT_GE(model.nbodies(), 15);
  model.gravity.setZero();
  Data data(model), dm(model);
  IntegratorWorkspace ws(model);
  std::mt19937 rng(9);
  VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv, kRateScale);
  for (int dof = 0; dof < model.nv; ++dof) {  // start near the springs' rest angles
    const int iq = model.qIndexOfDof(dof);
    if (iq >= 0) q[iq] *= kAngleScale;
  }
  auto fd = [&](const VecX& qs, const VecX& vs, VecX& a) { a = aba(model, data, qs, vs, internalTorques(model, qs, vs)); };
  computeMomentum(model, dm, q, v);
  const Force h0 = dm.h0;
  const Vec3 L0 = dm.L_com;
  double worst_lin = 0.0, worst_ang = 0.0;
  for (int k = 0; k < 10000; ++k) {
    stepRK4(model, ws, q, v, 1e-3, fd);
    if (k % 250 == 249) {
      computeMomentum(model, dm, q, v);
      worst_lin = std::max(worst_lin, (dm.h0.tail<3>() - h0.tail<3>()).norm() / h0.tail<3>().norm());
      worst_ang = std::max(worst_ang, (dm.h0.head<3>() - h0.head<3>()).norm() / h0.head<3>().norm());
    }
  }
  ASSERT_TRUE(q.allFinite() && v.allFinite());
  EXPECT_LT(worst_lin, 1e-9);
  EXPECT_LT(worst_ang, 1e-9);
  computeMomentum(model, dm, q, v);
  EXPECT_LT((dm.L_com - L0).norm() / L0.norm(), 1e-9);
}

// With gravity, the CoM of the free-floating humanoid follows c0 + vc0 t + g t^2 / 2
// whatever the internal torques do. 10 s at dt = 1 ms, 1e-9 relative (relDiff: against
// max(1, |c|) ~ 490 m of fall).
TEST(Integrators, CentreOfMassFollowsTheBallisticParabola) {
  const Model model = makeHumanoidTree();
  Data data(model), dm(model);
  IntegratorWorkspace ws(model);
  std::mt19937 rng(10);
  VecX q = model.randomConfiguration(rng), v = randomVector(rng, model.nv, kRateScale);
  for (int dof = 0; dof < model.nv; ++dof) {
    const int iq = model.qIndexOfDof(dof);
    if (iq >= 0) q[iq] *= kAngleScale;
  }
  auto fd = [&](const VecX& qs, const VecX& vs, VecX& a) { a = aba(model, data, qs, vs, internalTorques(model, qs, vs)); };
  computeCenterOfMass(model, dm, q, v);
  const Vec3 c0 = dm.com, vc0 = dm.vcom;
  double worst = 0.0;
  const double dt = 1e-3;
  for (int k = 1; k <= 10000; ++k) {
    stepRK4(model, ws, q, v, dt, fd);
    if (k % 250 == 0) {
      const double t = k * dt;
      computeCenterOfMass(model, dm, q, v);
      const Vec3 expected = c0 + vc0 * t + 0.5 * model.gravity * t * t;
      worst = std::max(worst, relDiff(VecX(dm.com), VecX(expected)));
    }
  }
  ASSERT_TRUE(q.allFinite() && v.allFinite());
  EXPECT_LT(worst, 1e-9);
}

TEST(Integrators, NamesRoundTripAndBadNamesAreRejected) {
  EXPECT_EQ(integratorFromName(integratorName(IntegratorType::RK4)), IntegratorType::RK4);
  EXPECT_EQ(integratorFromName("euler"), IntegratorType::SemiImplicitEuler);
  try {
    integratorFromName("verlet");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"verlet\""), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("rk4"), std::string::npos);
  }
}

// The integrators sweep the joints in runs (IntegratorWorkspace: consecutive vector-space joints
// as one loop, the Lie-group joints one by one): the same numbers as Model::integrate and
// Model::dexpInv, bit for bit, on a model that mixes every joint type in every order, and on a
// scene of two humans with a welded joint (reduceModel).
TEST(Integrators, RunsGiveModelIntegrateAndDexpInvBitForBit) {
  Model mixed;
  const Inertia I = box(1.0, Vec3(0.1, 0.2, 0.3));
  const Transform X(Mat3::Identity(), Vec3(0.1, 0.0, 0.2));
  int p = mixed.addBody(-1, Joint::free(), Transform(), I, "b0", "j0");
  p = mixed.addBody(p, Joint::revolute(Vec3::UnitZ()), X, I, "b1", "j1");
  p = mixed.addBody(p, Joint::prismatic(Vec3::UnitX()), X, I, "b2", "j2");
  p = mixed.addBody(p, Joint::spherical(), X, I, "b3", "j3");
  p = mixed.addBody(p, Joint::fixed(), X, I, "b4", "j4");
  p = mixed.addBody(p, Joint::universal(Vec3::UnitX(), Vec3::UnitY()), X, I, "b5", "j5");
  mixed.addBody(1, Joint::revolute(Vec3::UnitY()), X, I, "b6", "j6");  // not after its parent's DOFs
  std::vector<HumanParams> two(2);
  const Model scene = buildScene(two);
  std::vector<char> locked(scene.nv, 0);
  locked[scene.dofIndex("h0/r_knee_flexion")] = 1;
  const Model reduced = reduceModel(scene, locked, scene.neutral(), true).model;
  std::mt19937 rng(3);
  for (const Model* m : {&static_cast<const Model&>(mixed), &scene, &reduced}) {
    const IntegratorWorkspace w(*m);
    for (int trial = 0; trial < 50; ++trial) {
      VecX q = m->randomConfiguration(rng);
      const VecX v = randomVector(rng, m->nv, 3.0), u = randomVector(rng, m->nv, 0.1);
      const double dt = 1e-3 * (1 + trial);
      VecX a(m->nq), b(m->nq), da(m->nv), db(m->nv);
      m->integrate(q, v, dt, a);
      w.integrate(*m, q, v, dt, b);
      ASSERT_TRUE((a.array() == b.array()).all()) << "trial " << trial;
      m->dexpInv(u, v, da);
      w.dexpInv(*m, u, v, db);
      ASSERT_TRUE((da.array() == db.array()).all()) << "trial " << trial;
      w.integrate(*m, q, v, dt, q);  // in place, as semi-implicit Euler calls it
      ASSERT_TRUE((q.array() == a.array()).all()) << "trial " << trial;
    }
  }
}
