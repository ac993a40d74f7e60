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
#include "core/contact/rigid_step.hpp"
#include "core/multibody/reduce.hpp"
#include "core/control/prescribed_dynamics.hpp"
#include "core/human/human.hpp"
#include "core/sim/scenarios.hpp"
#include "core/sim/simulator.hpp"
#include "tests/ground_spheres.hpp"
#include "tests/lying_heap.hpp"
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

// ---- contact islands (islands.hpp): per-island blocks of G and per-island PGS ---------------

namespace {

/// A scene of three humans in random poses (one reduced model: three groups of trees) with two
/// ground contacts per human and a body-body contact for each pair in `links` (human a's body
/// against human b's). Contact shapes are distinct ids (ground contacts: other_shape -1).
struct IslandScene {
  Model full;
  ReducedModel r;
  VecX q, v;
  std::vector<Contact> contacts;
};

IslandScene islandScene(std::mt19937& rng, const std::vector<std::pair<int, int>>& links) {
  IslandScene s{buildScene(std::vector<HumanParams>(3)), {}, {}, {}, {}};
  s.q = s.full.randomConfiguration(rng);
  s.v = test::randomVector(rng, s.full.nv);
  s.r = reduceModel(s.full, std::vector<char>(s.full.nv, 0), s.q, true);
  Data d(s.full);
  forwardKinematics(s.full, d, s.q);
  std::uniform_int_distribution<int> body(0, kHumanBodies - 1);
  auto add = [&](int a, int b) {
    Contact c;
    c.body = a;
    c.other = b;
    c.shape = static_cast<int>(s.contacts.size());
    c.other_shape = b >= 0 ? 100 + c.shape : -1;
    c.point = d.X0[a].r + test::randomVector(rng, 3, 0.1);
    c.normal = test::randomVector(rng, 3).normalized();
    c.depth = 1e-3;
    s.contacts.push_back(c);
  };
  // interleaved: human 0, 1, 2, 0, 1, 2, then the links (islands are not contiguous in contact order)
  for (int rep = 0; rep < 2; ++rep)
    for (int h = 0; h < 3; ++h) add(h * kHumanBodies + body(rng), -1);
  for (const auto& [a, b] : links) {  // (a == b: a contact within one human, which links nothing)
    const int ba = body(rng);
    int bb = body(rng);
    if (a == b && bb == ba) bb = (ba + 1) % kHumanBodies;
    add(a * kHumanBodies + ba, b * kHumanBodies + bb);
  }
  return s;
}

/// The solver's island blocks as one dense matrix (zeros between islands), slot order.
MatX blockDiagonal(const RigidContactSolver& rs) {
  const int n = rs.contactCount();
  MatX G = MatX::Zero(3 * n, 3 * n);
  for (int i = 0; i < rs.islands().count(); ++i) {
    const int s0 = 3 * rs.islands().start(i), m = 3 * rs.islands().size(i);
    G.block(s0, s0, m, m) = rs.delassusBlock(i);
  }
  return G;
}


/// The scene of islandScene(links) through the solver, per route (articulated, with and without
/// prescribed DOFs; test impulses through ABA): `islands` islands whose first contacts are
/// `first` (islands by their first contact, each island's contacts in order); each island block
/// equals the block of J M^-1 J^T (J_F M_FF^-1 J_F^T) from CRBA over the whole scene to 1e-10, whose
/// entries between islands are zero; the per-island PGS impulses equal the dense whole-scene PGS
/// on the assembled G and the solver's whole-scene mode (setIslands(false): the one-block solve
/// of before) to 1e-12 (tolerance 1e-300: each runs until a sweep changes nothing), the recorded
/// forces too, and so do the drift projection's impulses; the solver's sweep count is the most
/// its islands' PGS take.
void expectIslandsMatchTheDenseScene(std::mt19937& rng, const std::vector<std::pair<int, int>>& links, int islands,
                                     const std::vector<int>& first) {
  IslandScene sc = islandScene(rng, links);
  const Model& m = sc.r.model;
  const int n = static_cast<int>(sc.contacts.size());
  Ground g;
  g.restitution = 0.5;
  g.friction = 0.3;
  ContactSettings set;
  set.friction = 0.9;
  RigidParams p;
  p.max_iterations = 40;
  p.tolerance = 1e-300;
  // the free velocity: every contact approaching at 1 m/s and sliding at up to 2 m/s (J has
  // full row rank: v_free = J^T (J J^T)^-1 w), so that each one's cone and mu matter
  VecX w_target = test::randomVector(rng, 3 * n, 2.0);
  for (int k = 0; k < n; ++k) w_target[3 * k] = -1.0;
  VecX v_free;
  {
    RigidContactSolver probe(m);
    std::vector<Contact> c = sc.contacts;
    probe.setup(sc.r, sc.q, sc.v, c, n, g, set);
    std::vector<ContactFrame> in_order(n);  // the frames in contact order
    for (int s = 0; s < n; ++s) in_order[probe.islands().contact(s)] = probe.frames()[s];
    const MatX J = contactJacobian(m, sc.q, in_order);
    v_free = J.transpose() * (J * J.transpose()).ldlt().solve(w_target);
  }
  std::vector<char> mask = test::randomSubset(rng, m.nv, 30);
  for (int i = 0; i < 6; ++i) mask[i] = 0;
  for (int route = 0; route < 3; ++route) {
    const std::vector<char>* prescribed = route == 1 ? &mask : nullptr;
    auto build = [&](RigidContactSolver& rs, std::vector<Contact>& contacts) {
      rs.setup(sc.r, sc.q, sc.v, contacts, n, g, set);
      if (route < 2) {
        rs.delassusArticulated(m, sc.q, prescribed);
      } else {
        Data da(m);
        const VecX tau = VecX::Zero(m.nv), a_base = aba(m, da, sc.q, sc.v, tau);
        ExternalForces Fs(m.nbodies(), Force::Zero());
        rs.delassus(m, sc.q, [&](const ExternalForces& f, VecX& out) {
          for (int i = 0; i < m.nbodies(); ++i) Fs[i] = 1e3 * f[i];
          out = (aba(m, da, sc.q, sc.v, tau, &Fs) - a_base) / 1e3;
        });
      }
      rs.solve(m, sc.q, v_free, p);
    };
    RigidContactSolver rs(m), whole(m);
    rs.reserve(n);
    whole.reserve(n);
    whole.setIslands(false);
    std::vector<Contact> contacts = sc.contacts, contacts_whole = sc.contacts;
    build(rs, contacts);
    build(whole, contacts_whole);
    const ContactIslands& isl = rs.islands();
    ASSERT_EQ(isl.count(), islands) << islands;
    ASSERT_EQ(whole.islands().count(), 1);
    // islands by their first contact, each island's contacts in order, every contact once
    std::vector<int> seen(n, 0);
    for (int i = 0; i < isl.count(); ++i) {
      EXPECT_EQ(isl.contact(isl.start(i)), first[i]) << islands;
      for (int s = isl.start(i); s + 1 < isl.start(i + 1); ++s) EXPECT_LT(isl.contact(s), isl.contact(s + 1));
      for (int s = isl.start(i); s < isl.start(i + 1); ++s) ++seen[isl.contact(s)];
    }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), n);
    // the reference: J M^-1 J^T (or J_F M_FF^-1 J_F^T) from CRBA over the whole scene, slot order
    Data dc(m);
    const MatX M = crba(m, dc, sc.q);
    const MatX J = contactJacobian(m, sc.q, rs.frames());
    const MatX Gref = prescribed ? freeDofsDelassus(M, J, *prescribed) : MatX(J * M.llt().solve(J.transpose()));
    const double scale = Gref.cwiseAbs().maxCoeff();
    const MatX G = blockDiagonal(rs);
    EXPECT_LT((G - Gref).cwiseAbs().maxCoeff(), 1e-10 * scale) << islands << " islands, route " << route;
    // impulses: per island = the dense PGS on the whole G = the solver's one-block solve
    VecX w0(3 * n), wm(3 * n), b(n), mu(n), lambda = VecX::Zero(3 * n);
    Data dk(m);
    forwardKinematics(m, dk, sc.q, v_free);
    contactVelocities(dk, rs.frames(), n, w0);
    forwardKinematics(m, dk, sc.q, sc.v);
    contactVelocities(dk, rs.frames(), n, wm);
    for (int s = 0; s < n; ++s) {
      const bool ground = contacts[isl.contact(s)].other < 0;
      mu[s] = ground ? g.friction : set.friction;
      const double e = ground ? g.restitution : 0.0;  // the impact target (docs/contact.md)
      b[s] = wm[3 * s] < 0.0 ? std::max(0.0, w0[3 * s] - (1.0 + e) * wm[3 * s]) : 0.0;
    }
    const PgsStats st = projectedGaussSeidel(G, w0, b, mu, n, p.max_iterations, p.tolerance, lambda);
    const double lscale = std::max(1e-3, lambda.cwiseAbs().maxCoeff());
    EXPECT_LT((rs.impulses().head(3 * n) - lambda).cwiseAbs().maxCoeff(), 1e-12 * lscale)
        << islands << " islands, route " << route;
    // sweeps: the most any island's PGS takes on its own block. At tolerance 1e-300 a PGS stops
    // at the first sweep that changes nothing, so the dense solve on the whole G may stop one
    // sweep apart: its rows' dot products are longer and round differently.
    int sweeps = 0;
    for (int i = 0; i < isl.count(); ++i) {
      const int s0 = isl.start(i), k = isl.size(i);
      VecX li = VecX::Zero(3 * k);
      sweeps = std::max(sweeps, projectedGaussSeidel(rs.delassusBlock(i), w0.segment(3 * s0, 3 * k), b.segment(s0, k),
                                                     mu.segment(s0, k), k, p.max_iterations, p.tolerance, li)
                                    .iterations);
    }
    EXPECT_EQ(rs.stats().iterations, sweeps) << islands << " islands, route " << route;
    EXPECT_LE(std::abs(rs.stats().iterations - st.iterations), 1) << islands << " islands, route " << route;
    VecX lw(3 * n);  // the one-block solve, back from its (contact-order) slots to rs's slots
    for (int s = 0; s < n; ++s) lw.segment<3>(3 * s) = whole.impulses().segment<3>(3 * isl.contact(s));
    EXPECT_LT((rs.impulses().head(3 * n) - lw).cwiseAbs().maxCoeff(), 1e-12 * lscale)
        << islands << " islands, route " << route;
    rs.recordForces(contacts, 1e-3);  // the outputs in the contacts' own order
    whole.recordForces(contacts_whole, 1e-3);
    for (int k = 0; k < n; ++k)
      EXPECT_NEAR(contacts[k].normal_force, contacts_whole[k].normal_force, 1e-12 * lscale / 1e-3) << k;
    // the drift projection: the first human's first contact 5 mm deep, the rest shallow
    contacts[0].depth = contacts_whole[0].depth = 5e-3;
    ExternalForces F(m.nbodies(), Force::Zero()), Fw(m.nbodies(), Force::Zero());
    ASSERT_TRUE(rs.projection(contacts, 1e-3, p, F));
    ASSERT_TRUE(whole.projection(contacts_whole, 1e-3, p, Fw));
    double fmax = 0.0, diff = 0.0;
    for (int i = 0; i < m.nbodies(); ++i) {
      fmax = std::max(fmax, Fw[i].cwiseAbs().maxCoeff());
      diff = std::max(diff, (F[i] - Fw[i]).cwiseAbs().maxCoeff());
    }
    EXPECT_GT(fmax, 0.0);
    EXPECT_LT(diff, 1e-12 * fmax) << islands << " islands, route " << route;
  }
}

}  // namespace

TEST(RigidContact, SeparateIslandsGiveTheDenseSceneBlocksAndImpulses) {
  // Three humans in one model with ground contacts only: three islands (contacts 0, 1, 2 are
  // humans 0, 1, 2 on the ground), and a contact within human 2 (it links nothing).
  std::mt19937 rng(41);
  expectIslandsMatchTheDenseScene(rng, {}, 3, {0, 1, 2});
  expectIslandsMatchTheDenseScene(rng, {{2, 2}}, 3, {0, 1, 2});
}

TEST(RigidContact, IslandsMergeWhenHumansTouchAndMatchTheDenseScene) {
  // A segment contact between humans 0 and 1 merges their islands ({0, 1}, {2}); 2-0 and 1-2
  // chain all three into one (the contacts' own order: the solve of before).
  std::mt19937 rng(42);
  expectIslandsMatchTheDenseScene(rng, {{2, 2}, {0, 1}}, 2, {0, 2});
  expectIslandsMatchTheDenseScene(rng, {{2, 0}, {1, 2}}, 1, {0});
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

TEST(RigidContact, AHumanOnItsOwnIslandMovesAsIfTheOthersWereNotThere) {
  // Two humans lying side by side 0.7 m apart (lyingHeap: body collision on) fall onto the
  // ground, 200 steps: two islands. Run again with the second human falling 2x as fast, and
  // turning: the first one's trajectory is the same, to the last bit here (1e-12 asked). The
  // islands are separate problems, each solved to its own convergence (one dense solve of the
  // scene stops on the scene's largest change), and the drift projection's response is taken at
  // the step's start state (at the end state it moved every DOF of the scene when any contact
  // was lifted).
  auto run = [](double fall, double turn, int& lifts) {
    auto sim = test::lyingHeap(2, 2, true, IntegratorType::SemiImplicitEuler);
    ContactSettings cs = sim->contactSettings();
    cs.model = ContactModel::Rigid;
    sim->setContactSettings(cs);
    const int r1 = humanRoots(sim->model())[1], iv = sim->model().idx_v[r1];
    VecX v = sim->v();
    v[iv + 2] += turn;  // about the pelvis frame's z: the long axis, lying
    v.segment<3>(iv + 3) *= fall;
    sim->setState(sim->q(), v);
    std::vector<VecX> states;
    int most = 0;
    lifts = 0;  // steps with a drift projection
    for (int k = 0; k < 200; ++k) {
      sim->step(1);
      most = std::max(most, sim->contactCount());
      lifts += sim->rigidProjectionStats().iterations > 0;
      for (int i = 0; i < sim->contactCount(); ++i) {
        const Contact& c = sim->contacts()[i];
        EXPECT_FALSE(c.other >= 0 && c.body / kHumanBodies != c.other / kHumanBodies);  // they do not touch
      }
      states.push_back(sim->q().head(sim->model().idx_q[r1]));
    }
    EXPECT_GE(most, 8);
    return states;
  };
  int lifts = 0;
  const std::vector<VecX> a = run(1.0, 0.0, lifts);
  for (const auto& [fall, turn] : {std::pair<double, double>{2.0, 0.0}, {2.0, 1.0}}) {
    const std::vector<VecX> b = run(fall, turn, lifts);
    EXPECT_GT(lifts, 0);  // the faster landing is lifted
    double diff = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) diff = std::max(diff, (a[k] - b[k]).cwiseAbs().maxCoeff());
    EXPECT_LT(diff, 1e-12) << fall << " " << turn;
  }
}
