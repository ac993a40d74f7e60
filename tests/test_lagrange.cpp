// Lagrange-multiplier dynamics (Baraff 1996 + Faure 1999) against independent routes:
// ABA (accelerations), RNEA (joint reaction wrenches), a dense reduced-coordinate KKT
// solve built from CRBA + kinematics (closed loops), and physics (trajectory following).
#include <gtest/gtest.h>

#include <cmath>

#include "core/anthrodyn.hpp"
#include "core/human/human.hpp"
#include "core/lagrange/lagrange.hpp"
#include "core/multibody/sample_models.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;
using anthrodyn::test::relDiff;

namespace {

ExternalForces randomFext(std::mt19937& rng, int n, double scale) {
  ExternalForces f(n);
  for (auto& x : f) x = test::randomVector(rng, 6, scale);
  return f;
}

/// Accelerations and joint forces of lagrange vs aba + rnea on one state.
void compareWithAba(const Model& model, std::mt19937& rng, const char* what) {
  Data d(model);
  LagrangeDynamics lag(model);
  const VecX q = model.randomConfiguration(rng);
  const VecX v = test::randomVector(rng, model.nv);
  const VecX tau = test::randomVector(rng, model.nv, 10.0);
  const ExternalForces fext = randomFext(rng, model.nbodies(), 5.0);
  const VecX a_aba = aba(model, d, q, v, tau, &fext);
  const VecX a_lag = lag.forwardDynamics(model, q, v, tau, &fext);
  // Both are O(N) recursions of a few hundred flops per body; 1e-9 relative leaves room
  // for the conditioning of the 24-body systems (the KKT matrix mixes kg and kg m^2).
  EXPECT_LT(relDiff(a_aba, a_lag), 1e-9) << what;
  // Multipliers = RNEA's transmitted forces at ABA's accelerations (same fext).
  rnea(model, d, q, v, a_aba, &fext);
  double worst = 0.0, scale = 1.0;
  for (int i = 0; i < model.nbodies(); ++i) {
    worst = std::max(worst, (d.f[i] - lag.jointForces()[i]).norm());
    scale = std::max(scale, d.f[i].norm());
  }
  // Forces are one solve removed from the accelerations (and the tree sums of up to 24
  // bodies' inertial forces): 1e-8 relative to the largest joint force.
  EXPECT_LT(worst / scale, 1e-8) << what;
  // jointTorques = S^T f = tau when nothing is prescribed.
  EXPECT_LT(relDiff(lag.jointTorques(), tau), 1e-8) << what;
}

/// Classical world acceleration of body point p from forwardKinematics' data.a (true
/// accelerations): R (a_o + alpha x p + w x (v_o + w x p)).
Vec3 pointAccelWorld(const Data& d, int b, const Vec3& p) {
  const Motion& v = d.v[b];
  const Motion& a = d.a[b];
  const Vec3 w = v.head<3>(), vp = v.tail<3>() + w.cross(p);
  return d.X0[b].rotation() * (a.tail<3>() + a.head<3>().cross(p) + w.cross(vp));
}

/// A point/weld/pin between bodies A and B (B = -1: world), or a trajectory row on A,
/// independently of core/lagrange/constraints.cpp: rows in joint space from kinematics.
struct RefConstraint {
  enum Kind { Link, PointFollow, OrientationFollow };
  int A, B;
  Vec3 pA, pB;
  bool weld;
  unsigned axes;
  Kind kind = Link;
  /// PointFollow: the target point's world acceleration; OrientationFollow: the target's
  /// world angular acceleration (d/dt of the world angular velocity).
  Vec3 target_acc = Vec3::Zero();
  int rows() const { return kind != Link ? 3 : weld ? 6 : __builtin_popcount(axes); }
};

/// Reduced dense KKT: [M -Jc^T; Jc 0] [qdd; lambda] = [tau - bias; -Jcdot v]. Jc built
/// column by column from unit velocities through forwardKinematics. Link rows are B - A
/// (point, then world angular velocity for welds); trajectory rows are A itself minus the
/// target (point, or world angular velocity), so their Jcdot v carries -target_acc.
void denseKkt(const Model& model, const VecX& q, const VecX& v, const VecX& tau,
              const std::vector<RefConstraint>& cons, VecX& qdd, VecX& lambda) {
  Data d(model);
  const MatX M = crba(model, d, q);
  const VecX bias = biasForces(model, d, q, v);
  int l = 0;
  for (const auto& c : cons) l += c.rows();
  MatX Jc(l, model.nv);
  VecX gvp(l);
  // Velocity-product part: accelerations with qdd = 0.
  forwardKinematics(model, d, q, v, VecX::Zero(model.nv));
  {
    int row = 0;
    for (const auto& c : cons) {
      if (c.kind == RefConstraint::PointFollow) {
        const Vec3 aA = pointAccelWorld(d, c.A, c.pA) - c.target_acc;
        for (int k = 0; k < 3; ++k) gvp[row++] = aA[k];
        continue;
      }
      if (c.kind == RefConstraint::OrientationFollow) {  // d/dt (R w) = R alpha
        const Vec3 alA = d.X0[c.A].rotation() * d.a[c.A].head<3>() - c.target_acc;
        for (int k = 0; k < 3; ++k) gvp[row++] = alA[k];
        continue;
      }
      const Vec3 aA = pointAccelWorld(d, c.A, c.pA);
      const Vec3 aB = c.B >= 0 ? pointAccelWorld(d, c.B, c.pB) : Vec3::Zero();
      for (int k = 0; k < 3; ++k)
        if (c.weld || (c.axes & (1u << k))) gvp[row++] = aB[k] - aA[k];
      if (c.weld) {
        const Vec3 alA = d.X0[c.A].rotation() * d.a[c.A].head<3>();
        const Vec3 alB = c.B >= 0 ? Vec3(d.X0[c.B].rotation() * d.a[c.B].head<3>()) : Vec3::Zero();
        for (int k = 0; k < 3; ++k) gvp[row++] = alB[k] - alA[k];
      }
    }
  }
  for (int j = 0; j < model.nv; ++j) {
    VecX e = VecX::Zero(model.nv);
    e[j] = 1.0;
    forwardKinematics(model, d, q, e);
    int row = 0;
    for (const auto& c : cons) {
      if (c.kind == RefConstraint::PointFollow) {
        const Vec3 vA = bodyPointVelocityWorld(d, c.A, c.pA);
        for (int k = 0; k < 3; ++k) Jc(row++, j) = vA[k];
        continue;
      }
      if (c.kind == RefConstraint::OrientationFollow) {
        const Vec3 wA = d.X0[c.A].rotation() * d.v[c.A].head<3>();
        for (int k = 0; k < 3; ++k) Jc(row++, j) = wA[k];
        continue;
      }
      const Vec3 vA = bodyPointVelocityWorld(d, c.A, c.pA);
      const Vec3 vB = c.B >= 0 ? bodyPointVelocityWorld(d, c.B, c.pB) : Vec3::Zero();
      for (int k = 0; k < 3; ++k)
        if (c.weld || (c.axes & (1u << k))) Jc(row++, j) = vB[k] - vA[k];
      if (c.weld) {
        const Vec3 wA = d.X0[c.A].rotation() * d.v[c.A].head<3>();
        const Vec3 wB = c.B >= 0 ? Vec3(d.X0[c.B].rotation() * d.v[c.B].head<3>()) : Vec3::Zero();
        for (int k = 0; k < 3; ++k) Jc(row++, j) = wB[k] - wA[k];
      }
    }
  }
  const int n = model.nv;
  MatX K = MatX::Zero(n + l, n + l);
  K.topLeftCorner(n, n) = M;
  K.topRightCorner(n, l) = -Jc.transpose();
  K.bottomLeftCorner(l, n) = Jc;
  VecX rhs(n + l);
  rhs << tau - bias, -gvp;
  const VecX x = K.fullPivLu().solve(rhs);
  qdd = x.head(n);
  lambda = x.tail(l);
}

/// Planar four-bar in the xy plane (revolute z joints, gravity along -y): crank and
/// rocker hinged to the world 0.5 m apart, the coupler hinged to the crank; the loop
/// closes coupler tip = rocker tip along x and y (z is implied by the planar joints).
Model makeFourBar() {
  Model m;
  m.gravity = Vec3(0, -9.81, 0);
  auto rod = [](double mass, double L) {
    return Inertia::fromMassComInertia(mass, Vec3(L / 2, 0, 0),
                                       Vec3(mass * 1e-4, mass * L * L / 12, mass * L * L / 12).asDiagonal());
  };
  const int crank = m.addBody(-1, Joint::revolute(Vec3::UnitZ()), Transform(), rod(1.0, 0.2), "crank", "j_crank");
  m.addBody(crank, Joint::revolute(Vec3::UnitZ()), Transform::translation(Vec3(0.2, 0, 0)), rod(2.0, 0.6), "coupler",
            "j_coupler");
  m.addBody(-1, Joint::revolute(Vec3::UnitZ()), Transform::translation(Vec3(0.5, 0, 0)), rod(1.5, 0.4), "rocker",
            "j_rocker");
  return m;
}

/// A loop between two hands, hand_a's point p = hand_b's point p (weld: also their orientations
/// equal), Baumgarte terms off, added to lag: on three random states the accelerations and
/// multipliers are the dense reduced KKT solve's to 1e-10 relative (dense LU against the
/// tree factorisation of 39 or 78 DOF plus the rows).
void expectHandLoopMatchesDenseKkt(const Model& model, LagrangeDynamics& lag, const std::string& hand_a,
                                   const std::string& hand_b, bool weld, std::mt19937& rng) {
  const int rh = model.bodyIndex(hand_a), lh = model.bodyIndex(hand_b);
  ASSERT_GE(rh, 0) << hand_a;
  ASSERT_GE(lh, 0) << hand_b;
  lag.setBaumgarte({0.0, 0.0});
  const Vec3 p(0.0, 0.0, -0.08);
  if (weld)
    lag.addLoopWeld(rh, p, lh, p, Mat3::Identity());
  else
    lag.addLoopPoint(rh, p, lh, p);
  for (int trial = 0; trial < 3; ++trial) {
    const VecX q = model.randomConfiguration(rng);
    const VecX v = test::randomVector(rng, model.nv);
    const VecX tau = test::randomVector(rng, model.nv, 10.0);
    VecX qdd_ref, lam_ref;
    denseKkt(model, q, v, tau, {{rh, lh, p, p, weld, 7u}}, qdd_ref, lam_ref);
    const VecX qdd = lag.forwardDynamics(model, q, v, tau);
    EXPECT_LT(relDiff(qdd, qdd_ref), 1e-10) << "trial " << trial;
    EXPECT_LT(relDiff(lag.constraintForces(), lam_ref), 1e-10) << "trial " << trial;
  }
}

/// The state and result of checkPrescribedDofs.
struct PrescribedRun {
  VecX q, v, tau, a;
};

/// DOF k prescribed to target(k) for every k in dofs, at a random state: the targets are met,
/// inverse dynamics of the result needs exactly jointTorques() (tau on the free DOFs, tau +
/// multiplier on the prescribed ones; 1e-8: one solve plus the RNEA sums), and released again
/// the result is ABA's.
PrescribedRun checkPrescribedDofs(const Model& model, std::mt19937& rng, const std::vector<int>& dofs,
                                  double (*target)(int)) {
  Data d(model);
  LagrangeDynamics lag(model);
  PrescribedRun r{model.randomConfiguration(rng), test::randomVector(rng, model.nv),
                  test::randomVector(rng, model.nv, 10.0), VecX()};
  for (int k : dofs) lag.prescribeAcceleration(k, target(k));
  r.a = lag.forwardDynamics(model, r.q, r.v, r.tau);
  for (int k : dofs) EXPECT_NEAR(r.a[k], target(k), 1e-9 * (1.0 + r.a.norm())) << "dof " << k;
  EXPECT_LT(relDiff(rnea(model, d, r.q, r.v, r.a), lag.jointTorques()), 1e-8);
  for (int k = 0; k < model.nv; ++k) {
    if (!lag.isPrescribed(k)) {
      EXPECT_NEAR(lag.jointTorques()[k], r.tau[k], 1e-8 * (1.0 + r.tau.norm())) << "dof " << k;
    }
  }
  lag.releaseAllDofs();
  EXPECT_LT(relDiff(lag.forwardDynamics(model, r.q, r.v, r.tau), aba(model, d, r.q, r.v, r.tau)), 1e-9);
  return r;
}

}  // namespace

// ---- tree dynamics = ABA, multipliers = RNEA ------------------------------------------------

TEST(Lagrange, MatchesAbaOnRandomFloatingTrees) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 24, true);
    compareWithAba(model, rng, ("floating seed " + std::to_string(seed)).c_str());
  }
}

TEST(Lagrange, MatchesAbaOnRandomFixedBaseTrees) {
  // Fixed base: the root joint is a constraint against the world (rows with the a_0 term).
  for (unsigned seed : {6u, 7u, 8u}) {
    std::mt19937 rng(seed);
    const Model model = makeRandomTree(rng, 24, false);
    compareWithAba(model, rng, ("fixed seed " + std::to_string(seed)).c_str());
  }
}

TEST(Lagrange, MatchesAbaOnHumanoidAndHuman) {
  std::mt19937 rng(21);
  compareWithAba(makeHumanoidTree(), rng, "humanoid tree");
  compareWithAba(buildHuman(HumanParams{}), rng, "human");
}

// A scene of different humans (a forest of three floating trees): accelerations, joint
// forces and torques = ABA + RNEA of the whole scene; prescribed DOFs in two of the humans.
TEST(Lagrange, ASceneOfDifferentHumansMatchesAbaAndRnea) {
  const Model model = buildScene({HumanParams{}, HumanParams{"female", 60, 1.62, 58, "default"},
                                  HumanParams{"male", 25, 1.88, 92, "default"}});
  ASSERT_EQ(Data(model).groups.size(), 4u);
  std::mt19937 rng(23);
  compareWithAba(model, rng, "three humans");
  // Prescribed DOFs in humans 1 and 2
  std::vector<int> dofs;
  for (int k = kHumanDofs + 7; k < model.nv; k += 5) dofs.push_back(k);
  const PrescribedRun r = checkPrescribedDofs(model, rng, dofs, [](int k) { return 0.05 * (k % 13) - 0.3; });
  // Human 0 has none: its accelerations are ABA's at that state (the humans do not interact).
  Data d(model);
  const VecX a0 = aba(model, d, r.q, r.v, r.tau);
  EXPECT_LT(relDiff(VecX(r.a.head(kHumanDofs)), VecX(a0.head(kHumanDofs))), 1e-9);
}

// forwardDynamics without extra rows runs one group of trees at a time in a group-sized
// buffer (a one-group model in the whole-scene one): the same arithmetic per body, so each
// human of a scene gets bit for bit what that human alone gets (buildHuman: one group),
// with and without prescribed DOFs.
TEST(Lagrange, GroupedSceneIsBitIdenticalToEachHumanAlone) {
  const std::vector<HumanParams> params{HumanParams{}, HumanParams{"female", 60, 1.62, 58, "default"},
                                        HumanParams{"male", 25, 1.88, 92, "default"}};
  Model scene;
  for (std::size_t k = 0; k < params.size(); ++k)
    appendHuman(scene, params[k], "h" + std::to_string(k) + "/", Vec3::Zero());
  ASSERT_EQ(Data(scene).groups.size(), 4u);
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Model> alone;
  for (const HumanParams& p : params) alone.push_back(buildHuman(p));
  const int nq1 = alone[0].nq, nv1 = alone[0].nv, nb1 = alone[0].nbodies();
  VecX q(scene.nq), v(scene.nv), tau(scene.nv);
  std::vector<VecX> qk, vk, tk;
  for (const Model& m : alone) {
    qk.push_back(m.randomConfiguration(rng));
    vk.push_back(VecX::NullaryExpr(m.nv, [&] { return U(rng); }));
    tk.push_back(VecX::NullaryExpr(m.nv, [&] { return 10.0 * U(rng); }));
  }
  for (std::size_t k = 0; k < alone.size(); ++k) {
    q.segment(k * nq1, nq1) = qk[k];
    v.segment(k * nv1, nv1) = vk[k];
    tau.segment(k * nv1, nv1) = tk[k];
  }
  LagrangeDynamics ls(scene);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {  // prescribed DOFs in every human: r_wrist_radial_deviation (universal), r_knee_flexion
      for (std::size_t k = 0; k < alone.size(); ++k) {
        ls.prescribeAcceleration(static_cast<int>(k) * nv1 + 20, 0.3);
        ls.prescribeAcceleration(static_cast<int>(k) * nv1 + 30, -0.2);
      }
    }
    const VecX qdd = ls.forwardDynamics(scene, q, v, tau);
    for (std::size_t k = 0; k < alone.size(); ++k) {
      LagrangeDynamics l1(alone[k]);
      if (pass == 1) {
        l1.prescribeAcceleration(20, 0.3);
        l1.prescribeAcceleration(30, -0.2);
      }
      const VecX& a1 = l1.forwardDynamics(alone[k], qk[k], vk[k], tk[k]);
      for (int j = 0; j < nv1; ++j) {
        EXPECT_EQ(qdd[k * nv1 + j], a1[j]) << "human " << k << " dof " << j << " pass " << pass;
        EXPECT_EQ(ls.jointTorques()[k * nv1 + j], l1.jointTorques()[j]) << "human " << k << " dof " << j;
      }
      for (int b = 0; b < nb1; ++b) {
        EXPECT_TRUE(ls.jointForces()[k * nb1 + b] == l1.jointForces()[b]) << "human " << k << " body " << b;
        EXPECT_TRUE(ls.bodyAccelerations()[k * nb1 + b] == l1.bodyAccelerations()[b]) << "human " << k << " body " << b;
      }
    }
  }
}

// An extra row between two humans couples their trees (Faure's Schur complement spans both).
TEST(Lagrange, HandsOfTwoHumansJoinedMatchDenseKkt) {
  const Model model = buildScene({HumanParams{}, HumanParams{"female", 40, 1.68, 62, "default"}});
  LagrangeDynamics lag(model);
  std::mt19937 rng(43);
  expectHandLoopMatchesDenseKkt(model, lag, "h0/r_hand", "h1/l_hand", false, rng);
  // Removed: the humans are independent again, and the result is ABA's.
  lag.clearConstraints();
  Data d(model);
  const VecX q = model.randomConfiguration(rng);
  const VecX v = test::randomVector(rng, model.nv);
  const VecX tau = test::randomVector(rng, model.nv, 10.0);
  EXPECT_LT(relDiff(lag.forwardDynamics(model, q, v, tau), aba(model, d, q, v, tau)), 1e-9);
}

TEST(Lagrange, RejectsBadInput) {
  const Model model = makeHumanoidTree();
  LagrangeDynamics lag(model);
  const VecX q = model.neutral(), v = VecX::Zero(model.nv);
  EXPECT_THROW(lag.forwardDynamics(model, q, v, VecX::Zero(3)), std::invalid_argument);
  EXPECT_THROW(lag.prescribeAcceleration(model.nv, 0.0), std::invalid_argument);
  EXPECT_THROW(lag.addLoopPoint(0, Vec3::Zero(), 0, Vec3::Zero()), std::invalid_argument);
  EXPECT_THROW(lag.addLoopPoint(0, Vec3::Zero(), 1, Vec3::Zero(), 0u), std::invalid_argument);
  EXPECT_THROW(lag.removeConstraint(99), std::invalid_argument);
  EXPECT_THROW(LagrangeDynamics{makeHumanoidTree(true)}, std::invalid_argument);  // massless links
}

// ---- prescribed DOFs ----------------------------------------------------------------------

TEST(Lagrange, PrescribedDofsMeetTargetsAndRneaGivesTheirTorques) {
  std::mt19937 rng(31);
  const Model model = makeRandomTree(rng, 20, true);
  std::vector<int> dofs;
  for (int k = 1; k < model.nv; k += 3) dofs.push_back(k);  // every third DOF, all joint types
  checkPrescribedDofs(model, rng, dofs, [](int k) { return 0.1 * k - 1.0; });
}

// The constraint bases: duality with S for every joint type at random q, and the layout
// the factorisation relies on for rotational joints (linear rows [0; 1] first, then
// purely rotational columns).
TEST(Lagrange, JointForceBasesAreDualWithLinearRowsFirst) {
  std::mt19937 rng(41);
  const Joint joints[] = {Joint::fixed(),
                          Joint::revolute(Vec3(0.3, -0.5, 0.8)),
                          Joint::revolute(-Vec3::UnitY()),
                          Joint::prismatic(Vec3(1.0, 2.0, -0.5)),
                          Joint::universal(-Vec3::UnitY(), Vec3::UnitX()),
                          Joint::universal(Vec3(1, 1, 0), Vec3(0, 0.2, 1)),
                          Joint::euler("yxz"),
                          Joint::euler(Vec3(1, 0, 0.3), Vec3(0, 1, 0), Vec3(0.2, 0, 1)),
                          Joint::spherical(),
                          Joint::free()};
  for (const Joint& J : joints) {
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<double> q(J.nq), qd(J.nv, 0.0), lo(J.nq, -1.2), hi(J.nq, 1.2);
      J.random(rng, lo.data(), hi.data(), q.data());
      MatS S, F, T;
      Vec6 cJ;
      J.motion(q.data(), qd.data(), S, cJ);
      jointForceBases(J, S, F, T);
      const char* name = jointTypeName(J.type);
      ASSERT_EQ(F.cols(), J.nv) << name;
      ASSERT_EQ(T.cols(), 6 - J.nv) << name;
      if (J.nv > 0) {
        EXPECT_LT((S.transpose() * F - MatX::Identity(J.nv, J.nv)).norm(), 1e-12) << name;
      }
      if (J.nv > 0 && J.nv < 6) {
        EXPECT_LT((T.transpose() * S).norm(), 1e-12) << name;
      }
      Mat6 FT;
      FT.leftCols(J.nv) = F;
      FT.rightCols(6 - J.nv) = T;
      EXPECT_GT(std::abs(FT.determinant()), 1e-6) << name;  // together a basis of force space
      const bool rotational = J.type != JointType::Prismatic && J.type != JointType::Free;
      if (!rotational) continue;
      Eigen::Matrix<double, 6, 3> lin = Eigen::Matrix<double, 6, 3>::Zero();
      lin.bottomRows<3>().setIdentity();
      EXPECT_EQ(T.leftCols<3>(), lin) << name;
      EXPECT_EQ(T.rightCols(T.cols() - 3).bottomRows<3>().norm(), 0.0) << name;
    }
  }
}

// Prescriptions change between calls (the bases are rebuilt only then) and the S(q)-dependent
// F columns of prescribed universal and Euler DOFs follow q at every call.
TEST(Lagrange, PrescriptionChangesBetweenCallsOnTheHuman) {
  std::mt19937 rng(43);
  const Model model = buildHuman(HumanParams{});
  Data d(model);
  LagrangeDynamics lag(model);
  const int wrist = model.dofIndex("r_wrist_radial_deviation"), shoulder = model.dofIndex("r_shoulder_rotation");
  const int knee = model.dofIndex("l_knee_flexion");
  ASSERT_GE(wrist, 0);
  ASSERT_GE(shoulder, 0);
  ASSERT_GE(knee, 0);
  for (int step = 0; step < 6; ++step) {
    const VecX q = model.randomConfiguration(rng);
    const VecX v = test::randomVector(rng, model.nv);
    const VecX tau = test::randomVector(rng, model.nv, 10.0);
    if (step == 1) {
      lag.prescribeAcceleration(wrist, 0.5);
      lag.prescribeAcceleration(shoulder, -1.5);
      lag.prescribeAcceleration(knee, 2.0);
    }
    if (step == 3) lag.releaseDof(shoulder);
    if (step == 5) lag.releaseAllDofs();
    const VecX a = lag.forwardDynamics(model, q, v, tau);
    if (lag.isPrescribed(wrist)) {
      EXPECT_NEAR(a[wrist], 0.5, 1e-9 * (1.0 + a.norm())) << "step " << step;
    }
    if (lag.isPrescribed(shoulder)) {
      EXPECT_NEAR(a[shoulder], -1.5, 1e-9 * (1.0 + a.norm())) << "step " << step;
    }
    if (lag.isPrescribed(knee)) {
      EXPECT_NEAR(a[knee], 2.0, 1e-9 * (1.0 + a.norm())) << "step " << step;
    }
    if (step == 0 || step == 5) {
      EXPECT_LT(relDiff(a, aba(model, d, q, v, tau)), 1e-9) << "step " << step;
    } else {
      EXPECT_LT(relDiff(rnea(model, d, q, v, a), lag.jointTorques()), 1e-8) << "step " << step;
    }
  }
}

// ---- closed loops (Faure) vs a dense KKT solve -------------------------------------------------

TEST(Lagrange, FourBarMatchesDenseKkt) {
  const Model model = makeFourBar();
  LagrangeDynamics lag(model);
  lag.setBaumgarte({0.0, 0.0});  // pure acceleration-level rows, as in the reference
  lag.addLoopPoint(model.bodyIndex("coupler"), Vec3(0.6, 0, 0), model.bodyIndex("rocker"), Vec3(0.4, 0, 0), 3u);
  std::mt19937 rng(41);
  for (int trial = 0; trial < 5; ++trial) {
    const VecX q = model.randomConfiguration(rng);
    const VecX v = test::randomVector(rng, model.nv, 2.0);
    const VecX tau = test::randomVector(rng, model.nv, 1.0);
    VecX qdd_ref, lam_ref;
    denseKkt(model, q, v, tau, {{1, 2, Vec3(0.6, 0, 0), Vec3(0.4, 0, 0), false, 3u}}, qdd_ref, lam_ref);
    const VecX qdd = lag.forwardDynamics(model, q, v, tau);
    // Small well-posed systems (3 DOF, 2 rows) away from the linkage's singular poses:
    // 1e-10 relative is ~5 digits above double rounding.
    EXPECT_LT(relDiff(qdd, qdd_ref), 1e-10) << "trial " << trial;
    EXPECT_LT(relDiff(lag.constraintForces(), lam_ref), 1e-10) << "trial " << trial;
  }
}

TEST(Lagrange, HumanWithHandsJoinedMatchesDenseKkt) {
  const Model model = buildHuman(HumanParams{});
  LagrangeDynamics lag(model);
  std::mt19937 rng(42);
  expectHandLoopMatchesDenseKkt(model, lag, "r_hand", "l_hand", true, rng);
}

// A world pin and both trajectory kinds (3 rows each) on one human at a time t: the
// accelerations and multipliers of a dense reduced KKT solve built from the targets'
// accelerations alone (the position and velocity targets only enter the Baumgarte terms,
// off here).
TEST(Lagrange, WorldPinAndTrajectoriesMatchDenseKkt) {
  const Model model = buildHuman(HumanParams{});
  const int rh = model.bodyIndex("r_hand"), lf = model.bodyIndex("l_foot"), head = model.bodyIndex("head");
  ASSERT_GE(rh, 0);
  ASSERT_GE(lf, 0);
  ASSERT_GE(head, 0);
  auto point = [](double t) {
    PointTarget s;
    s.position = Vec3(0.2 * std::sin(3 * t), 0.1, 0.05 * t);
    s.velocity = Vec3(0.6 * std::cos(3 * t), 0.0, 0.05);
    s.acceleration = Vec3(-1.8 * std::sin(3 * t), 0.7 * std::cos(t), 0.5 + t);
    return s;
  };
  auto orientation = [](double t) {
    OrientationTarget o;
    o.rotation = so3Exp(Vec3(0.1 * t, -0.2, 0.3));
    o.angular_velocity = Vec3(0.1, 0.2 * t, 0.0);
    o.angular_acceleration = Vec3(1.5 * std::sin(2 * t), -0.7, 0.4 * std::cos(t));
    return o;
  };
  const Vec3 p_hand(0.0, 0.0, -0.08), p_foot(0.1, 0.0, -0.05);
  LagrangeDynamics lag(model);
  lag.setBaumgarte({0.0, 0.0});
  lag.addWorldPin(rh, p_hand, Vec3(0.3, -0.4, 1.1));
  lag.addPointTrajectory(lf, p_foot, point);
  lag.addOrientationTrajectory(head, orientation);
  ASSERT_EQ(lag.numConstraintRows(), 9);
  std::mt19937 rng(44);
  for (int trial = 0; trial < 3; ++trial) {
    const double t = 0.37 + trial;
    const VecX q = model.randomConfiguration(rng);
    const VecX v = test::randomVector(rng, model.nv);
    const VecX tau = test::randomVector(rng, model.nv, 10.0);
    VecX qdd_ref, lam_ref;
    denseKkt(model, q, v, tau,
             {{rh, -1, p_hand, Vec3::Zero(), false, 7u},
              {lf, -1, p_foot, Vec3::Zero(), false, 7u, RefConstraint::PointFollow, point(t).acceleration},
              {head, -1, Vec3::Zero(), Vec3::Zero(), false, 7u, RefConstraint::OrientationFollow,
               orientation(t).angular_acceleration}},
             qdd_ref, lam_ref);
    const VecX qdd = lag.forwardDynamics(model, q, v, tau, t);
    // 39 DOF + 9 rows, dense LU vs the tree factorisation and Faure's rows: 1e-10 relative.
    EXPECT_LT(relDiff(qdd, qdd_ref), 1e-10) << "trial " << trial;
    EXPECT_LT(relDiff(lag.constraintForces(), lam_ref), 1e-10) << "trial " << trial;
    EXPECT_GT(lam_ref.norm(), 1.0) << "trial " << trial;  // the rows carry real forces
  }
}

TEST(Lagrange, RemovingConstraintsRestoresTreeDynamics) {
  const Model model = makeHumanoidTree();
  std::mt19937 rng(43);
  LagrangeDynamics lag(model);
  Data d(model);
  const int id = lag.addWorldPin(model.bodyIndex("r_hand"), Vec3::Zero(), Vec3(0.3, -0.2, 1.0));
  const VecX q = model.randomConfiguration(rng), v = test::randomVector(rng, model.nv),
             tau = test::randomVector(rng, model.nv);
  const VecX a_pinned = lag.forwardDynamics(model, q, v, tau);
  const VecX a_aba = aba(model, d, q, v, tau);
  EXPECT_GT(relDiff(a_pinned, a_aba), 1e-3);  // the pin changes the motion
  lag.removeConstraint(id);
  EXPECT_EQ(lag.numConstraintRows(), 0);
  EXPECT_LT(relDiff(lag.forwardDynamics(model, q, v, tau), a_aba), 1e-9);
}

// ---- trajectories -------------------------------------------------------------------------

TEST(Lagrange, TrajectoryMatchesAbaOverOneSecond) {
  // RK4 at 1 ms for 1 s from random joint velocities under gravity, with a joint-space PD
  // hold (tau = -20 q - 2 v on DOFs with a coordinate; the floating root free). Both
  // methods integrate the same ODE; their per-call difference (~1e-13 relative) grows over
  // 1000 steps of this mildly chaotic motion to far below the 1e-6 required. (Without the
  // PD hold, constant torques spin the light hands up to >100 rad/s into gimbal lock,
  // where any two methods part ways: that is a test of the ODE, not of the solver.)
  for (int which = 0; which < 2; ++which) {
    const Model model = which == 0 ? makeHumanoidTree() : buildHuman(HumanParams{});
    std::mt19937 rng(51);
    Data d(model);
    LagrangeDynamics lag(model);
    IntegratorWorkspace w1(model), w2(model);
    VecX q1 = model.neutral();
    VecX v1 = test::randomVector(rng, model.nv, 0.5);
    VecX q2 = q1, v2 = v1;
    VecX tau(model.nv);
    auto pd = [&](const VecX& q, const VecX& v) {
      for (int k = 0; k < model.nv; ++k) {
        const int iq = model.qIndexOfDof(k);
        tau[k] = iq >= 0 ? -20.0 * q[iq] - 2.0 * v[k] : 0.0;
      }
    };
    for (int k = 0; k < 1000; ++k) {
      stepRK4(model, w1, q1, v1, 1e-3, [&](const VecX& q, const VecX& v, VecX& a) {
        pd(q, v);
        a = aba(model, d, q, v, tau);
      });
      stepRK4(model, w2, q2, v2, 1e-3, [&](const VecX& q, const VecX& v, VecX& a) {
        pd(q, v);
        a = lag.forwardDynamics(model, q, v, tau);
      });
    }
    VecX dq;
    model.difference(q1, q2, dq);
    EXPECT_LT(dq.norm(), 1e-6) << (which == 0 ? "humanoid tree" : "human");
    EXPECT_LT((v1 - v2).norm(), 1e-6) << (which == 0 ? "humanoid tree" : "human");
    VecX moved;
    model.difference(model.neutral(), q1, moved);
    EXPECT_GT(moved.norm(), 0.1);  // the comparison is over a real motion
  }
}

namespace {

/// A fixed-base arm: spherical shoulder, revolute elbow ("fore"), universal wrist ("hand").
Model makeArm() {
  Model model;
  const Inertia I = Inertia::fromMassComInertia(1.5, Vec3(0, 0, -0.15), Vec3(0.02, 0.02, 0.004).asDiagonal());
  const int ua = model.addBody(-1, Joint::spherical(), Transform::translation(Vec3(0, 0, 1.4)), I, "upper", "shoulder");
  const int fa = model.addBody(ua, Joint::revolute(Vec3::UnitY()), Transform::translation(Vec3(0, 0, -0.3)), I,
                               "fore", "elbow");
  model.addBody(fa, Joint::universal(Vec3::UnitY(), Vec3::UnitX()), Transform::translation(Vec3(0, 0, -0.3)), I,
                "hand", "wrist");
  return model;
}

/// One RK4 step of the reduced dynamics with the trajectory rows at each stage time.
void stepWithTrajectories(const Model& model, LagrangeDynamics& lag, IntegratorWorkspace& iw, VecX& q, VecX& v,
                          const VecX& tau, double t0, double dt) {
  static constexpr double kStage[4] = {0.0, 0.5, 0.5, 1.0};  // stepRK4 calls fd once per stage, in order
  int stage = 0;
  stepRK4(model, iw, q, v, dt, [&](const VecX& qs, const VecX& vs, VecX& a) {
    a = lag.forwardDynamics(model, qs, vs, tau, t0 + kStage[stage++] * dt);
  });
}

}  // namespace

TEST(Lagrange, PointTrajectoryIsFollowed) {
  // The arm's hand point follows a smooth closed curve that starts at rest where the hand
  // is. Reduced coordinates, RK4 at 1 ms for 1 s, the trajectory row evaluated at each RK4
  // stage time.
  const Model model = makeArm();
  const int fa = model.bodyIndex("fore"), hand = model.bodyIndex("hand");
  VecX q = model.neutral();
  q[model.idx_q[fa]] = 0.8;  // bent elbow: away from the straight-arm singularity
  VecX v = VecX::Zero(model.nv);
  Data d(model);
  forwardKinematics(model, d, q);
  const Vec3 p_body(0, 0, -0.1);
  const Vec3 p0 = bodyPointWorld(d, hand, p_body);
  const double A = 0.05, w = 2.0 * 3.14159265358979;
  auto target = [=](double t) {
    PointTarget s;
    s.position = p0 + A * Vec3(1 - std::cos(w * t), 0.5 * (1 - std::cos(2 * w * t)), 0.3 * std::sin(w * t) * std::sin(w * t));
    s.velocity = A * Vec3(w * std::sin(w * t), w * std::sin(2 * w * t), 0.3 * w * std::sin(2 * w * t));
    s.acceleration = A * w * w * Vec3(std::cos(w * t), 2 * std::cos(2 * w * t), 0.6 * std::cos(2 * w * t));
    return s;
  };
  LagrangeDynamics lag(model);
  lag.addPointTrajectory(hand, p_body, target);
  IntegratorWorkspace iw(model);
  const VecX tau = VecX::Zero(model.nv);
  const double dt = 1e-3;
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t0 = k * dt;
    stepWithTrajectories(model, lag, iw, q, v, tau, t0, dt);
    forwardKinematics(model, d, q);
    worst = std::max(worst, (bodyPointWorld(d, hand, p_body) - target(t0 + dt).position).norm());
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Lagrange, OrientationTrajectoryIsFollowed) {
  // The arm's hand turns along R_d(t) = Rz(a(t)) Rx(b(t)) R0 (two non-commuting rotations,
  // from rest at the hand's orientation R0) while gravity swings the rest of the arm:
  // w = a' z + b' Rz(a) x, dw/dt = a'' z + b'' Rz(a) x + a' b' z x Rz(a) x (world frame).
  // Reduced RK4 at 1 ms for 1 s, the rows evaluated at each stage time.
  const Model model = makeArm();
  const int fa = model.bodyIndex("fore"), hand = model.bodyIndex("hand");
  VecX q = model.neutral();
  q[model.idx_q[fa]] = 0.8;
  VecX v = VecX::Zero(model.nv);
  Data d(model);
  forwardKinematics(model, d, q);
  const Mat3 R0 = bodyRotationWorld(d, hand);
  const double w = 2.0 * 3.14159265358979, A = 0.6, B = 0.4;
  auto target = [=](double t) {
    const double a = A * (1 - std::cos(w * t)), ad = A * w * std::sin(w * t), add = A * w * w * std::cos(w * t);
    const double b = B * std::sin(w * t) * std::sin(w * t), bd = B * w * std::sin(2 * w * t),
                 bdd = 2 * B * w * w * std::cos(2 * w * t);
    const Mat3 Rz = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
    const Vec3 x = Rz * Vec3::UnitX();
    OrientationTarget o;
    o.rotation = Rz * Eigen::AngleAxisd(b, Vec3::UnitX()).toRotationMatrix() * R0;
    o.angular_velocity = ad * Vec3::UnitZ() + bd * x;
    o.angular_acceleration = add * Vec3::UnitZ() + bdd * x + ad * bd * Vec3::UnitZ().cross(x);
    return o;
  };
  LagrangeDynamics lag(model);
  lag.addOrientationTrajectory(hand, target);
  IntegratorWorkspace iw(model);
  const VecX tau = VecX::Zero(model.nv);
  const double dt = 1e-3;
  double worst = 0.0, turned = 0.0;
  const Vec3 p0 = bodyPointWorld(d, hand, Vec3::Zero());
  double swung = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t0 = k * dt;
    stepWithTrajectories(model, lag, iw, q, v, tau, t0, dt);
    forwardKinematics(model, d, q);
    const Mat3 R = bodyRotationWorld(d, hand);
    worst = std::max(worst, so3Log(R * target(t0 + dt).rotation.transpose()).norm());
    turned = std::max(turned, so3Log(R * R0.transpose()).norm());
    swung = std::max(swung, (bodyPointWorld(d, hand, Vec3::Zero()) - p0).norm());
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(turned, 0.5);  // a real turn (the target reaches ~1.2 rad)
  EXPECT_GT(swung, 0.05);  // and the free DOFs moved under gravity meanwhile [m]
}

TEST(Lagrange, WorldPinHoldsItsPointWhileTheBodySwings) {
  // A floating trunk with an arm on a revolute shoulder hangs from the arm's tip, pinned to
  // the world, and swings down under gravity from rest (RK4 at 1 ms for 1 s, default
  // Baumgarte terms; only revolute and free joints, so no gimbal lock on the way): the point
  // stays put, and Newton holds for the whole body with the pin force as the only external
  // force besides gravity: dp/dt = M g - (the pin's multipliers, constraintForces() being
  // the force on B = the world).
  Model model;
  const int trunk = model.addBody(-1, Joint::free(), Transform::identity(),
                                  Inertia::fromMassComInertia(10.0, Vec3(0, 0, -0.3), Vec3(0.5, 0.4, 0.1).asDiagonal()),
                                  "trunk", "root");
  const int arm = model.addBody(trunk, Joint::revolute(Vec3::UnitY()), Transform::translation(Vec3(0, 0.2, 0)),
                                 Inertia::fromMassComInertia(2.0, Vec3(0, 0, 0.15), Vec3(0.02, 0.02, 0.004).asDiagonal()),
                                 "arm", "shoulder");
  const Vec3 p_body(0, 0, 0.3);  // the arm's tip
  VecX q = model.neutral(), v = VecX::Zero(model.nv);
  q[model.idx_q[arm]] = 0.7;  // the arm raised forward: the centre of mass is off the pin's vertical
  Data d(model);
  forwardKinematics(model, d, q);
  const Vec3 pin = bodyPointWorld(d, arm, p_body);
  computeCenterOfMass(model, d, q, v);
  const Vec3 c0 = d.com;
  LagrangeDynamics lag(model);
  lag.addWorldPin(arm, p_body, pin);
  IntegratorWorkspace iw(model);
  const VecX tau = VecX::Zero(model.nv);
  const double M = model.totalMass(), dt = 1e-3, h = 1e-6;
  double worst = 0.0, newton = 0.0;
  for (int k = 0; k < 1000; ++k) {
    stepWithTrajectories(model, lag, iw, q, v, tau, k * dt, dt);
    forwardKinematics(model, d, q);
    worst = std::max(worst, (bodyPointWorld(d, arm, p_body) - pin).norm());
    if (k % 100 == 0) {
      // Linear momentum rate by a central difference along (v, a): p(t +- h).
      const VecX a = lag.forwardDynamics(model, q, v, tau);
      const Vec3 force = -lag.constraintForces();
      VecX qp(model.nq), qm(model.nq);
      model.integrate(q, v, h, qp);
      model.integrate(q, v, -h, qm);
      computeMomentum(model, d, qp, v + h * a);
      const Vec3 pp = linear(d.h0);
      computeMomentum(model, d, qm, v - h * a);
      const Vec3 pdot = (pp - linear(d.h0)) / (2 * h);
      newton = std::max(newton, (pdot - M * model.gravity - force).norm() / (M * model.gravity.norm()));
    }
  }
  computeCenterOfMass(model, d, q, v);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(newton, 1e-6);  // central difference error O(h^2) and O(eps / h) ~ 1e-10 of body weight
  EXPECT_GT((d.com - c0).norm(), 0.05);  // it swung [m]
}
