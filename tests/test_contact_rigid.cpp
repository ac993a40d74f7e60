// The rigid contact model (core/contact/delassus.*, pgs.*, rigid_step.*, the Simulator's rigid
// time stepping; docs/contact.md "Rigid model").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/crba.hpp"
#include "core/algorithms/kinematics.hpp"
#include "core/contact/contact_settings.hpp"
#include "core/contact/delassus.hpp"
#include "core/control/prescribed_dynamics.hpp"
#include "core/human/human.hpp"
#include "core/sim/scenarios.hpp"
#include "core/sim/simulator.hpp"
#include "tests/ground_spheres.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

/// The human in a random pose with n contacts at random points on random bodies, half of them
/// against the ground (B = -1), half between two bodies, random unit normals.
std::vector<ContactFrame> randomContacts(const Model& m, const VecX& q, std::mt19937& rng, int n) {
  Data d(m);
  forwardKinematics(m, d, q);
  std::uniform_int_distribution<int> body(0, m.nbodies() - 1);
  std::vector<ContactFrame> out(n);
  for (int k = 0; k < n; ++k) {
    ContactFrame& c = out[k];
    c.body_a = body(rng);
    c.body_b = k % 2 ? body(rng) : -1;
    if (c.body_b == c.body_a) c.body_b = -1;
    c.point = d.X0[c.body_a].r + test::randomVector(rng, 3, 0.1);
    c.pa = d.X0[c.body_a].point(c.point);
    if (c.body_b >= 0) c.pb = d.X0[c.body_b].point(c.point);
    c.dirs = contactBasis(test::randomVector(rng, 3).normalized());
  }
  return out;
}

/// J (3n x nv) column by column: the contact velocities of each unit generalized velocity.
MatX contactJacobian(const Model& m, const VecX& q, const std::vector<ContactFrame>& frames) {
  const int n = static_cast<int>(frames.size());
  Data d(m);
  MatX J(3 * n, m.nv);
  VecX e = VecX::Zero(m.nv), w(3 * n);
  for (int i = 0; i < m.nv; ++i) {
    e.setZero();
    e[i] = 1.0;
    forwardKinematics(m, d, q, e);
    contactVelocities(d, frames, n, w);
    J.col(i) = w;
  }
  return J;
}

/// The reference G with the DOFs of `prescribed` held: J_F M_FF^-1 J_F^T over the free DOFs F.
MatX freeDofsDelassus(const MatX& M, const MatX& J, const std::vector<char>& prescribed) {
  std::vector<int> F_idx;
  for (int i = 0; i < static_cast<int>(prescribed.size()); ++i)
    if (!prescribed[i]) F_idx.push_back(i);
  const int nf = static_cast<int>(F_idx.size());
  MatX MFF(nf, nf), JF(J.rows(), nf);
  for (int r = 0; r < nf; ++r) {
    JF.col(r) = J.col(F_idx[r]);
    for (int c = 0; c < nf; ++c) MFF(r, c) = M(F_idx[r], F_idx[c]);
  }
  return JF * MFF.llt().solve(JF.transpose());
}

}  // namespace

TEST(RigidContact, ContactModelAndRigidSettingsParseAndCheck) {
  EXPECT_EQ(contactModelFromName("rigid"), ContactModel::Rigid);
  EXPECT_STREQ(contactModelName(ContactModel::Rigid), "rigid");
  EXPECT_EQ(contactModelFromName(contactModelName(ContactModel::Compliant)), ContactModel::Compliant);
  EXPECT_NE(test::errorMessage([] { contactModelFromName("soft"); }).find("compliant or rigid"), std::string::npos);
  ContactSettings ok;
  ok.model = ContactModel::Rigid;
  EXPECT_NO_THROW(checkContactSettings(ok));
  auto expectBad = [&](auto edit, const char* field) {
    ContactSettings s = ok;
    edit(s.rigid);
    EXPECT_NE(test::errorMessage([&] { checkContactSettings(s); }).find(field), std::string::npos) << field;
  };
  expectBad([](RigidParams& r) { r.max_iterations = 0; }, "max_iterations");
  expectBad([](RigidParams& r) { r.max_iterations = 1000000; }, "max_iterations");
  expectBad([](RigidParams& r) { r.tolerance = 0.0; }, "tolerance");
  expectBad([](RigidParams& r) { r.tolerance = NAN; }, "tolerance");
  expectBad([](RigidParams& r) { r.tolerance = 2.0; }, "tolerance");
  expectBad([](RigidParams& r) { r.slop = -1e-3; }, "slop");
  expectBad([](RigidParams& r) { r.slop = 0.1; }, "slop");
  expectBad([](RigidParams& r) { r.slop = INFINITY; }, "slop");
}

TEST(RigidContact, DelassusByTestImpulsesAndByArticulatedBodyMatchCrba) {
  std::mt19937 rng(14);
  const Model m = buildHuman(HumanParams());
  for (int trial = 0; trial < 3; ++trial) {
    const VecX q = m.randomConfiguration(rng);
    const VecX v = test::randomVector(rng, m.nv);  // the response does not depend on v
    const int n = 6;
    const std::vector<ContactFrame> frames = randomContacts(m, q, rng, n);
    // Dense reference: J M^-1 J^T with M from CRBA.
    Data dc(m);
    const MatX M = crba(m, dc, q);
    const MatX J = contactJacobian(m, q, frames);
    const MatX Gref = J * M.llt().solve(J.transpose());
    // (a) test impulses through ABA: dv = qdd(fext + s F) - qdd(fext), / s.
    Data da(m), kin(m);
    const VecX tau = test::randomVector(rng, m.nv);
    const VecX a_base = aba(m, da, q, v, tau);
    ExternalForces F(m.nbodies(), Force::Zero()), Fs(m.nbodies(), Force::Zero());
    VecX dv(m.nv), w(3 * n);
    MatX Ga(3 * n, 3 * n), Gb(3 * n, 3 * n);
    const double s = 1e3;
    auto response = [&](const ExternalForces& f, VecX& out) {
      for (int i = 0; i < m.nbodies(); ++i) Fs[i] = s * f[i];
      out = (aba(m, da, q, v, tau, &Fs) - a_base) / s;
    };
    delassusTestImpulse(m, kin, q, frames, n, response, F, dv, w, Ga);
    // (b) O(N) per column from ABA's factorisation.
    ArticulatedDelassus art(m);
    Data db(m);
    art(m, db, q, frames, n, Gb);
    const double scale = Gref.cwiseAbs().maxCoeff();
    EXPECT_LT((Ga - Gref).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial;
    EXPECT_LT((Gb - Gref).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial;
    EXPECT_LT((Gb - Gb.transpose()).cwiseAbs().maxCoeff(), 1e-10 * scale);
  }
}

TEST(RigidContact, DelassusByTestImpulsesWithPrescribedDofsIsTheFreeDofsResponse) {
  // With some DOFs prescribed (controlled), the test impulses through the hybrid solver see
  // only the free DOFs: G = J_F M_FF^-1 J_F^T.
  std::mt19937 rng(15);
  const Model m = buildHuman(HumanParams());
  const VecX q = m.randomConfiguration(rng), v = test::randomVector(rng, m.nv);
  const int n = 4;
  const std::vector<ContactFrame> frames = randomContacts(m, q, rng, n);
  DofTargets targets(m.nv);
  targets.prescribed = test::randomSubset(rng, m.nv, 20);
  targets.qdd = test::randomVector(rng, m.nv);
  Data dc(m);
  const MatX M = crba(m, dc, q);
  const MatX J = contactJacobian(m, q, frames);
  const MatX Gref = freeDofsDelassus(M, J, targets.prescribed);
  for (Algorithm alg : {Algorithm::ABA, Algorithm::Lagrange, Algorithm::CRBA}) {
    PrescribedDynamics pd(m, alg);
    pd(m, q, v, targets);
    const VecX a_base = pd.qdd();
    ExternalForces F(m.nbodies(), Force::Zero()), Fs(m.nbodies(), Force::Zero());
    Data kin(m);
    VecX dv(m.nv), w(3 * n);
    MatX G(3 * n, 3 * n);
    auto response = [&](const ExternalForces& f, VecX& out) {
      for (int i = 0; i < m.nbodies(); ++i) Fs[i] = 1e3 * f[i];
      pd(m, q, v, targets, &Fs);
      out = (pd.qdd() - a_base) / 1e3;
    };
    delassusTestImpulse(m, kin, q, frames, n, response, F, dv, w, G);
    EXPECT_LT((G - Gref).cwiseAbs().maxCoeff(), 1e-10 * Gref.cwiseAbs().maxCoeff()) << algorithmName(alg);
  }
  // The O(N)-per-column method from hybrid dynamics' factorisation: the same G.
  ArticulatedDelassus art(m);
  Data db(m);
  MatX Gb(3 * n, 3 * n);
  art(m, db, q, frames, n, Gb, &targets.prescribed);
  EXPECT_LT((Gb - Gref).cwiseAbs().maxCoeff(), 1e-10 * Gref.cwiseAbs().maxCoeff());
}

TEST(RigidContact, ArticulatedDelassusWithEveryJointPrescribedIsTheRigidBodyResponse) {
  // Every joint DOF prescribed (the `stand` scenario's angle control): the human answers an
  // impulse as one rigid body, G = J_b M_c^-1 J_b^T with the 6 x 6 composite inertia M_c of the
  // floating base (CRBA's top-left block); also partly prescribed ball joints (random masks)
  // and no DOF prescribed (an all-zero mask = nullptr).
  std::mt19937 rng(16);
  const Model m = buildHuman(HumanParams());
  ArticulatedDelassus art(m);
  Data db(m), dc(m);
  for (int trial = 0; trial < 3; ++trial) {
    const VecX q = m.randomConfiguration(rng);
    const int n = 5;
    const std::vector<ContactFrame> frames = randomContacts(m, q, rng, n);
    const MatX M = crba(m, dc, q);
    const MatX J = contactJacobian(m, q, frames);
    const double scale = (J * M.llt().solve(J.transpose())).cwiseAbs().maxCoeff();
    std::vector<std::vector<char>> masks;
    masks.emplace_back(m.nv, 1);
    for (int k = 0; k < 6; ++k) masks.back()[k] = 0;  // the floating base free
    masks.push_back(test::randomSubset(rng, m.nv, 1 + trial * 15));
    masks.emplace_back(m.nv, 0);
    for (const std::vector<char>& mask : masks) {
      const int nf = static_cast<int>(std::count(mask.begin(), mask.end(), 0));
      const MatX Gref = freeDofsDelassus(M, J, mask);
      MatX G(3 * n, 3 * n), G0(3 * n, 3 * n);
      art(m, db, q, frames, n, G, &mask);
      EXPECT_LT((G - Gref).cwiseAbs().maxCoeff(), 1e-10 * scale) << trial << " prescribed " << m.nv - nf;
      EXPECT_LT((G - G.transpose()).cwiseAbs().maxCoeff(), 1e-10 * scale);
      if (nf == m.nv) {
        art(m, db, q, frames, n, G0);
        EXPECT_LT((G - G0).cwiseAbs().maxCoeff(), 1e-12 * scale);
      }
    }
  }
}

// ---- the rigid step on single bodies (the Simulator with ContactModel::Rigid) ----------------

namespace {

constexpr double kG = 9.81;

/// A free body of the given mass and central inertia with contact spheres (radius r, centres
/// in body coordinates) on a rigid ground of friction mu, restitution e and unit normal n.
std::unique_ptr<Simulator> rigidBody(double mass, const Mat3& Ic, const std::vector<Vec3>& centres, double r,
                                     double mu, double e, const Vec3& n = Vec3::UnitZ(),
                                     Algorithm alg = Algorithm::ABA) {
  Model m;
  m.addBody(-1, Joint::free(), Transform(), Inertia::fromMassComInertia(mass, Vec3::Zero(), Ic), "body", "root");
  m.gravity = Vec3(0, 0, -kG);
  auto sim = std::make_unique<Simulator>(m);
  sim->setAlgorithm(alg);
  const ContactShapes shapes = test::groundSpheres(0, centres, r);
  sim->setContactShapes(shapes);
  Ground g;
  g.enabled = true;
  g.friction = mu;
  g.restitution = e;
  g.normal = n;
  sim->setGround(g);
  ContactSettings cs;
  cs.model = ContactModel::Rigid;
  sim->setContactSettings(cs);
  sim->setTimeStep(1e-3);
  return sim;
}

/// A 0.3 x 0.2 x 0.1 m box of `mass` on spheres of radius 1 cm at its four bottom corners.
const Vec3 kHalf(0.15, 0.1, 0.05);
constexpr double kCornerR = 0.01;
std::unique_ptr<Simulator> rigidBox(double mass, double mu, const Vec3& n = Vec3::UnitZ()) {
  const Mat3 Ic = (mass / 3.0) * Vec3(kHalf.y() * kHalf.y() + kHalf.z() * kHalf.z(),
                                      kHalf.x() * kHalf.x() + kHalf.z() * kHalf.z(),
                                      kHalf.x() * kHalf.x() + kHalf.y() * kHalf.y())
                                     .asDiagonal();
  std::vector<Vec3> corners;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      corners.push_back(Vec3(sx * (kHalf.x() - kCornerR), sy * (kHalf.y() - kCornerR), -kHalf.z() + kCornerR));
  return rigidBody(mass, Ic, corners, kCornerR, mu, 0.0, n);
}

/// A solid ball of radius 0.1 m and `mass` (its contact sphere the ball itself).
std::unique_ptr<Simulator> rigidBall(double mass, double mu, double e, Algorithm alg = Algorithm::ABA) {
  return rigidBody(mass, (0.4 * mass * 0.01) * Mat3::Identity(), {Vec3::Zero()}, 0.1, mu, e, Vec3::UnitZ(), alg);
}

double totalNormalForce(const Simulator& sim) {
  double f = 0.0;
  for (int k = 0; k < sim.contactCount(); ++k) f += sim.contacts()[k].normal_force;
  return f;
}

/// |f_t| <= mu f_n (1 + 1e-9) at every contact of the last step.
void expectInCone(const Simulator& sim) {
  for (int k = 0; k < sim.contactCount(); ++k) {
    const Contact& c = sim.contacts()[k];
    EXPECT_GE(c.normal_force, 0.0);
    EXPECT_LE(c.friction.norm(), sim.ground().friction * c.normal_force * (1.0 + 1e-9) + 1e-300);
    EXPECT_NEAR(c.friction.dot(c.normal), 0.0, 1e-9 * (1.0 + c.normal_force));
  }
}

/// Full state with the free body at position p, orientation quat (x, y, z, w) and body-frame
/// velocity [w; v].
void place(Simulator& sim, const Vec3& p, const Eigen::Vector4d& quat, const Vec6& v) {
  VecX q(7);
  q << p, quat;
  sim.setState(q, v);
}

const Eigen::Vector4d kUpright(0, 0, 0, 1);

}  // namespace

TEST(RigidContact, RestingBodyNormalForceIsItsWeight) {
  {  // a ball: one contact
    auto sim = rigidBall(2.0, 0.8, 0.0);
    place(*sim, Vec3(0, 0, 0.1 - 1e-4), kUpright, Vec6::Zero());
    sim->step(200);
    ASSERT_EQ(sim->contactCount(), 1);
    EXPECT_NEAR(totalNormalForce(*sim) / (2.0 * kG), 1.0, 1e-6);
    EXPECT_GE(sim->rigidSolverStats().iterations, 1);
    EXPECT_TRUE(sim->rigidSolverStats().converged);
    EXPECT_LE(sim->contacts()[0].depth, sim->contactSettings().rigid.slop * (1 + 1e-9));
  }
  {  // a box on four corners (statically indeterminate: only the total is determined)
    auto sim = rigidBox(3.0, 0.8);
    place(*sim, Vec3(0, 0, kHalf.z() - 1e-4), kUpright, Vec6::Zero());
    sim->step(200);
    ASSERT_EQ(sim->contactCount(), 4);
    EXPECT_NEAR(totalNormalForce(*sim) / (3.0 * kG), 1.0, 1e-6);
    EXPECT_NEAR(sim->footLoads()[0].force.z() / (3.0 * kG), 1.0, 1e-6);
    EXPECT_LT(sim->footLoads()[0].cop.head<2>().norm(), 1e-6);  // the centre of pressure under the CoM
    EXPECT_LT(std::abs(sim->v()[5]), 1e-9);
  }
}

TEST(RigidContact, DriftProjectionLiftsADeepBodyToTheSlopWithoutVelocity) {
  // Started 5 mm deep: one step lifts it to the slop (the post-step projection), and it gains
  // no velocity from that (no Baumgarte push-out, so no bounce).
  auto sim = rigidBall(2.0, 0.8, 0.0);
  const double slop = sim->contactSettings().rigid.slop;
  place(*sim, Vec3(0, 0, 0.1 - 5e-3), kUpright, Vec6::Zero());
  sim->step(1);
  EXPECT_GE(sim->rigidProjectionStats().iterations, 1);
  EXPECT_NEAR(sim->q()[2], 0.1 - slop, 1e-9);
  EXPECT_LT(std::abs(sim->v()[5]), 1e-9);
  for (int k = 0; k < 50; ++k) {
    sim->step(1);
    EXPECT_LE(sim->contacts()[0].depth, slop * (1.0 + 1e-9));
    EXPECT_LT(std::abs(sim->v()[5]), 1e-9);
  }
}

// The sliding block and the incline under the rigid model are ContactPhysics.SlidingBlock* and
// ContactPhysics.Incline* (tests/test_contact_stage.cpp, run under both models).

TEST(RigidContact, RestitutionGivesTheReboundRatioAndNeverAddsEnergy) {
  // A vertical drop (no spin: semi-implicit Euler's free flight then loses energy every step,
  // -m g^2 h^2 / 2, so any gain is the contact's).
  for (double e : {0.0, 0.5, 0.9, 1.0}) {
    auto sim = rigidBall(1.0, 0.8, e);
    place(*sim, Vec3(0, 0, 0.6), kUpright, Vec6::Zero());
    double v_impact = 0.0, v_rebound = -HUGE_VAL, z_contact = 0.0;
    bool hit = false;
    auto energy = [&] { return sim->kineticEnergy() + sim->potentialEnergy(); };
    double E = energy();
    for (int k = 0; k < 700; ++k) {
      const double vz_before = sim->v()[5];
      sim->step(1);
      const double E1 = energy();
      EXPECT_LE(E1, E + 1e-12 * std::abs(E)) << "e = " << e << " step " << k;
      E = E1;
      if (!hit && sim->contactCount() > 0) {
        hit = true;
        v_impact = -vz_before;
        z_contact = sim->q()[2];
      }
      if (hit) v_rebound = std::max(v_rebound, sim->v()[5]);
      if (hit && e == 0.0) {
        EXPECT_LE(sim->q()[2], z_contact + 1e-9);  // never bounces
      }
    }
    ASSERT_TRUE(hit);
    EXPECT_GT(v_impact, 3.0);
    if (e > 0.0) {
      EXPECT_NEAR(v_rebound / v_impact, e, 1e-2 * e) << e;
    } else {
      EXPECT_LT(v_rebound, 1e-9);
    }
  }
}

TEST(RigidContact, AbaAndLagrangeGiveTheSameImpulsesAndTheSameDropAndBounce) {
  std::unique_ptr<Simulator> sims[2] = {rigidBall(1.5, 0.6, 0.5, Algorithm::ABA),
                                        rigidBall(1.5, 0.6, 0.5, Algorithm::Lagrange)};
  Vec6 v;
  v << 2.0, -1.0, 0.5, 0.7, 0.0, -0.5;
  for (auto& s : sims) place(*s, Vec3(0, 0, 0.4), Eigen::Vector4d(0.1, 0.2, 0.3, 0.9).normalized(), v);
  double worst_impulse = 0.0;
  int contact_steps = 0;
  for (int k = 0; k < 1000; ++k) {  // 1 s: drop, bounces, rolling
    for (auto& s : sims) s->step(1);
    expectInCone(*sims[0]);  // the spinning ball slides on landing: friction on the cone's edge
    ASSERT_EQ(sims[0]->contactCount(), sims[1]->contactCount()) << k;
    for (int c = 0; c < sims[0]->contactCount(); ++c) {
      const Contact &a = sims[0]->contacts()[c], &b = sims[1]->contacts()[c];
      worst_impulse = std::max(worst_impulse, (a.force() - b.force()).norm() * 1e-3);
      ++contact_steps;
    }
  }
  EXPECT_GT(contact_steps, 100);
  EXPECT_LT(worst_impulse, 1e-9);  // N s
  EXPECT_LT((sims[0]->q() - sims[1]->q()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((sims[0]->v() - sims[1]->v()).cwiseAbs().maxCoeff(), 1e-6);
}

// ---- the human ---------------------------------------------------------------------------

TEST(RigidContact, StandingHumanGroundReactionIsTheWeightWithPenetrationUnderTheTolerance) {
  auto sim = makeScenario("stand", 1);
  ContactSettings cs = sim->contactSettings();
  cs.model = ContactModel::Rigid;
  sim->setContactSettings(cs);
  const double weight = -sim->model().totalMass() * sim->model().gravity.z();
  const double tolerance = 2.0 * cs.rigid.slop;  // the stated resting tolerance (docs/contact.md)
#ifdef __SANITIZE_ADDRESS__
  const int steps = 300;
#else
  const int steps = 1000;
#endif
  double worst_fz = 0.0, deepest = 0.0;
  for (int k = 0; k < steps; ++k) {
    sim->step(1);
    for (int c = 0; c < sim->contactCount(); ++c) {
      const Contact& ct = sim->contacts()[c];
      deepest = std::max(deepest, ct.depth);
      EXPECT_LE(ct.friction.norm(), sim->ground().friction * ct.normal_force * (1.0 + 1e-9) + 1e-300);
    }
    if (k < 100) continue;  // the first touch-down of the statue (it starts touching)
    double fz = 0.0;
    for (const FootLoad& f : sim->footLoads()) fz += f.force.z();
    worst_fz = std::max(worst_fz, std::abs(fz / weight - 1.0));
  }
  EXPECT_GE(sim->contactCount(), 6);
  EXPECT_LT(worst_fz, 1e-2);  // ground reaction = weight within 1 %
  EXPECT_LT(deepest, tolerance);
  EXPECT_TRUE(sim->rigidSolverStats().converged) << sim->rigidSolverStats().iterations;
}

TEST(RigidContact, AbaAndLagrangeGiveTheSameImpulsesOnTheHuman) {
  // The same state (the standing human, every joint angle-controlled) under both methods: one
  // rigid step, the same contact impulses. ABA builds G from hybrid dynamics' factorisation
  // (O(N) per column), Lagrange by test impulses through its own prescribed solve. Two humans:
  // one factorisation per group of the scene, the contacts of both in one G.
  for (int humans : {1, 2}) {
    std::unique_ptr<Simulator> sims[2] = {makeScenario("stand", humans, Algorithm::ABA),
                                          makeScenario("stand", humans, Algorithm::Lagrange)};
    for (auto& s : sims) {
      ContactSettings cs = s->contactSettings();
      cs.model = ContactModel::Rigid;
      s->setContactSettings(cs);
      s->step(20);
    }
    sims[1]->setState(sims[0]->q(), sims[0]->v());
    sims[0]->setState(sims[0]->q(), sims[0]->v());
    for (auto& s : sims) s->step(1);
    ASSERT_EQ(sims[0]->contactCount(), sims[1]->contactCount());
    ASSERT_GE(sims[0]->contactCount(), 6 * humans);
    for (int c = 0; c < sims[0]->contactCount(); ++c)
      EXPECT_LT((sims[0]->contacts()[c].force() - sims[1]->contacts()[c].force()).norm() * 1e-3, 1e-9)
          << humans << " humans, contact " << c;
  }
}
