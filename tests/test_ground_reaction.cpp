// Ground reactions under the feet (core/mocap/ground_reaction.hpp): a synthetic one-leg
// stance with a known foot force recovered through BVH text, force plates replacing the
// estimate (and the residual they leave), the vendored walks against published gait data,
// and the sole geometry, centre of pressure and option checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "core/algorithms/aba.hpp"
#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/momentum.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/mocap/mocap_dynamics.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

using anthrodyn::test::kDeg;
using anthrodyn::test::kPi;

/// A human standing on the right foot (flat, fixed on the floor z = 0) while the arms,
/// the raised left leg, the trunk and the head move smoothly; the stance ankle sways by
/// half a degree. The joint angles are analytic functions of time, the root follows from
/// the fixed foot, the CoM starts over the sole's centroid, and the amplitudes keep the
/// centre of pressure within 3 cm of it (inside the sole). v and a by central differences
/// on the manifold (h = 1e-4 s: error ~1e-8, far below the differentiation error studied).
/// The only external force is the one on the right foot, so it is the RNEA root wrench of
/// the exact (q, v, a), and the joint torques are RNEA's with that foot force applied:
/// ABA with those torques and that force reproduces the motion (checked below).
struct Stance {
  MatX Q, V, A;   ///< N x nq, nv, nv
  MatX W;         ///< N x 6: foot wrench [n about the world origin; f], world
  MatX Tau;       ///< N x nv: joint torques (root part ~0)
  double dt = 1.0 / 120.0;
};

Stance simulateStance(const Model& m, const FootSoles& soles, int N, double dt = 1.0 / 120.0) {
  const int rf = m.bodyIndex("r_foot");
  Data data(m);
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& s : soles[0].points) centroid += 0.25 * s;
  auto angles = [&](double t, double a1, double a2) {
    VecX q = m.neutral();
    auto set = [&](const char* n, double deg) { q[m.qIndexOfDof(m.dofIndex(n))] = deg * kDeg; };
    auto osc = [&](double amp, double f, double ph) { return amp * std::sin(2 * kPi * f * t + ph); };
    set("l_hip_flexion", 35 + osc(5, 0.7, 2));
    set("l_knee_flexion", 60 + osc(8, 0.9, 1.1));
    set("l_shoulder_abduction", 20);
    set("r_shoulder_abduction", 20 + osc(20, 0.6, 1));
    set("l_shoulder_flexion", osc(15, 0.8, 0));
    set("l_elbow_flexion", 30);
    set("r_elbow_flexion", 30 + osc(20, 1.1, 0.5));
    set("thoracic_rotation", osc(5, 0.5, 0.3));
    set("neck_flexion", osc(5, 0.4, 0.0));
    set("r_knee_flexion", 5);
    set("r_hip_flexion", 2.5);
    set("r_ankle_dorsiflexion", a1 + osc(0.5, 0.3, 0));
    set("r_ankle_inversion", a2 + osc(0.5, 0.35, 1));
    return q;
  };
  auto place = [&](VecX q) {  // root so that the right foot is flat with its ankle at (0, 0, h_a)
    forwardKinematics(m, data, q);
    const Mat3 Rf = data.X0[rf].rotation(), Rp = data.X0[0].rotation();
    const Vec3 pf = data.X0[rf].pointInverse(Vec3::Zero()), pp = data.X0[0].pointInverse(Vec3::Zero());
    const Mat3 R = Rf.transpose();
    q.segment<3>(0) = Vec3(0, 0, -soles[0].points[0].z()) + R * (pp - pf) - m.Xtree[0].r;
    q.segment<4>(3) = Quat(R * Rp).coeffs();
    return q;
  };
  // Baseline ankle angles [deg] putting the CoM over the sole centroid at t = 0 (Newton).
  double a1 = 0, a2 = 0;
  auto err = [&](double x, double y) {
    const VecX q = place(angles(0, x, y));
    forwardKinematics(m, data, q);
    centerOfMassFromKinematics(m, data);
    return Eigen::Vector2d(data.com.x() - centroid.x(), data.com.y() - centroid.y());
  };
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d e = err(a1, a2);
    if (e.norm() < 1e-12) break;
    Eigen::Matrix2d J;
    const double h = 1e-5;
    J.col(0) = (err(a1 + h, a2) - e) / h;
    J.col(1) = (err(a1, a2 + h) - e) / h;
    const Eigen::Vector2d d = J.inverse() * (-e);
    a1 += d[0];
    a2 += d[1];
  }
  Stance s;
  s.dt = dt;
  s.Q.resize(N, m.nq);
  s.V.resize(N, m.nv);
  s.A.resize(N, m.nv);
  s.W.resize(N, 6);
  s.Tau.resize(N, m.nv);
  VecX d1(m.nv), d2(m.nv);
  for (int k = 0; k < N; ++k) {
    const double t = k * s.dt, h = 1e-4;
    const VecX q = place(angles(t, a1, a2)), qp = place(angles(t + h, a1, a2)), qm = place(angles(t - h, a1, a2));
    m.difference(qm, qp, d1);
    const VecX v = d1 / (2 * h);
    m.difference(q, qp, d1);
    m.difference(q, qm, d2);
    const VecX a = (d1 + d2) / (h * h);
    s.Q.row(k) = q.transpose();
    s.V.row(k) = v.transpose();
    s.A.row(k) = a.transpose();
    const VecX r = rnea(m, data, q, v, a);
    const Mat3 R = data.X0[0].rotation();
    const Vec3 F = R * r.segment<3>(3), n = R * r.head<3>(), pp = data.X0[0].pointInverse(Vec3::Zero());
    s.W.block<1, 3>(k, 0) = (n + pp.cross(F)).transpose();
    s.W.block<1, 3>(k, 3) = F.transpose();
    ExternalForces fx(m.nbodies(), Force::Zero());
    forwardKinematics(m, data, q);
    fx[rf] = data.X0[rf].applyForce(s.W.row(k).transpose());
    s.Tau.row(k) = rnea(m, data, q, v, a, &fx).transpose();
  }
  return s;
}

/// The stance written as BVH text (cm, 12 digits) and read back.
BvhMotion stanceBvh(const Model& m, const Stance& s) {
  std::stringstream io;
  writeBvh(io, humanToBvh(m, s.Q, s.dt, BvhUnit::Centimeter));
  return parseBvh(io, "stance.bvh");
}

using anthrodyn::test::rms;

/// Wrench [n about the origin; f] at the root of rnea(q, v, a) in the world (the external
/// wrench those kinematics need).
Force rootWrench(const Model& m, Data& data, const VecX& q, const VecX& v, const VecX& a) {
  const VecX r = rnea(m, data, q, v, a);
  const Mat3 R = data.X0[0].rotation();
  const Vec3 F = R * r.segment<3>(3), n = R * r.head<3>(), pp = data.X0[0].pointInverse(Vec3::Zero());
  return spatial(n + pp.cross(F), F);
}

}  // namespace

TEST(GroundReaction, SyntheticStanceRecoversTheFootForce) {
  const HumanParams p;
  const Model m = buildHuman(p);
  const FootSoles soles = footSoles(humanAnthropometry(p));
  const Stance s = simulateStance(m, soles, 241);
  const int N = static_cast<int>(s.Q.rows());
  const double Wt = m.totalMass() * m.gravity.norm();
  Data data(m);
  // The ground truth is consistent: no root torque is left once the foot force is applied,
  // and forward dynamics with those torques and that force reproduce the accelerations.
  EXPECT_LT(s.Tau.leftCols(6).cwiseAbs().maxCoeff(), 1e-8 * Wt);
  const int rf = m.bodyIndex("r_foot");
  for (int k = 0; k < N; k += 40) {  // a few frames: the torque-driven human under that foot force
    const VecX q = s.Q.row(k).transpose(), v = s.V.row(k).transpose(), tau = s.Tau.row(k).transpose();
    ExternalForces fx(m.nbodies(), Force::Zero());
    forwardKinematics(m, data, q);
    fx[rf] = data.X0[rf].applyForce(s.W.row(k).transpose());
    const VecX qdd = aba(m, data, q, v, tau, &fx);
    EXPECT_LT((qdd - s.A.row(k).transpose()).cwiseAbs().maxCoeff(), 1e-6) << k;
  }
  // The foot force stays physical: pushing, inside the friction cone, CoP inside the sole.
  for (int k = 0; k < N; ++k) {
    EXPECT_GT(s.W(k, 5), 0.9 * Wt) << k;
    EXPECT_LT(s.W.row(k).segment(3, 2).norm(), 0.1 * s.W(k, 5)) << k;
  }

  MocapOptions opt = mocapOptionsFor(p);
  opt.retarget.unit = BvhUnit::Centimeter;
  opt.lagrange = true;
  const MocapResult r = mocapInverseDynamics(m, stanceBvh(m, s), opt);
  ASSERT_EQ(r.first_frame, 0);
  ASSERT_EQ(r.q.rows(), N);
  const int b0 = r.interior_begin, ni = r.interior_end - r.interior_begin;
  ASSERT_GT(ni, 150);
  // Contact: the right foot in every interior frame, the raised left foot in none; the
  // floor found at the sole (z = 0) and the flat sole left untilted.
  EXPECT_EQ(r.feet.contact[0].segment(b0, ni).sum(), ni);
  EXPECT_EQ(r.feet.contact[1].segment(b0, ni).sum(), 0);
  EXPECT_NEAR(r.feet.floor_z, 0.0, 1e-6);
  EXPECT_LT(r.feet.sole_tilt_deg[0], 0.1);

  // 1. The estimate is the kinematic wrench, all of it on the stance foot: nothing left at
  //    the pelvis, nothing on the other foot.
  // 2. So its error is the differentiation error and nothing else: est - true equals the
  //    root wrench of (q, v_sg, a_sg) minus that of (q, v, a) (the true one), to rounding.
  // 3. That error is small against the force's dynamic part (its deviation from body weight).
  MatX err(ni, 6), dyn(ni, 3);
  for (int i = 0; i < ni; ++i) {
    const int k = b0 + i;
    const VecX q = s.Q.row(k).transpose();
    const Force w_sg = rootWrench(m, data, q, r.v.row(k).transpose(), r.a.row(k).transpose());
    const Force w_true = s.W.row(k).transpose();
    const Force est = r.feet.wrench[0].row(k).transpose();
    EXPECT_LT(r.feet.wrench[1].row(k).norm(), 1e-9) << k;
    EXPECT_LT(r.root_force_world.row(k).norm(), 1e-4 * Wt) << k;
    EXPECT_LT((est - w_sg).cwiseAbs().maxCoeff(), 1e-4 * Wt) << k;
    EXPECT_LT(((est - w_true) - (w_sg - w_true)).norm(), 1e-4 * Wt) << k;
    err.row(i) = (est - w_true).transpose();
    dyn.row(i) = (w_true.tail<3>() - Vec3(0, 0, Wt)).transpose();
  }
  const double rel_force = rms(err.rightCols(3)) / rms(dyn);
  // 4. Joint torques: RNEA with the estimated foot force against the torques of the truth.
  const MatX terr = (r.tau - s.Tau).middleRows(b0, ni).rightCols(m.nv - 6);
  const double rel_tau = rms(terr) / rms(s.Tau.middleRows(b0, ni).rightCols(m.nv - 6));
  std::cout << "one-leg stance: foot force error RMS " << rms(err.rightCols(3)) << " N (" << rel_force
            << " of the dynamic part, RMS " << rms(dyn) << " N); joint torque error relative RMS " << rel_tau
            << ", max " << terr.cwiseAbs().maxCoeff() << " N m; Lagrange vs RNEA " << r.lagrange_max_rel_diff << "\n";
  EXPECT_LT(rel_force, 0.02);
  EXPECT_LT(rel_tau, 0.02);
  // The Lagrange route with the same foot forces agrees with RNEA.
  EXPECT_LT(r.lagrange_max_rel_diff, 1e-8);
}

namespace {

/// A stance's true foot wrench, at its sampling rate, as one force plate "ground" in the
/// BVH's world frame (Y up: BVH X = our y, Y = our z, Z = our x; metres), scaled by `gain`.
ForcePlateData stancePlate(const Stance& fine, double gain) {
  const int n = static_cast<int>(fine.W.rows());
  const double rate = 1.0 / fine.dt;
  Mat3 W;  // BVH -> ours (humanToBvh's axes)
  W << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  ForcePlateData d;
  d.source = "plate.mot";
  d.time.resize(n);
  ForcePlate fp;
  fp.name = "ground";
  fp.force.setZero(n, 3);
  fp.cop.setZero(n, 3);
  fp.torque.setZero(n, 3);
  for (int k = 0; k < n; ++k) {
    d.time[k] = k / rate;
    Vec3 cop;
    double tz;
    const Force w = gain * fine.W.row(k).transpose();
    centreOfPressure(w, 0.0, cop, tz);
    fp.force.row(k) = (W.transpose() * linear(w)).transpose();
    fp.cop.row(k) = (W.transpose() * cop).transpose();
    fp.torque.row(k) = (W.transpose() * Vec3(0, 0, tz)).transpose();
  }
  d.plates.push_back(fp);
  return d;
}

}  // namespace

TEST(GroundReaction, PlatesReplaceTheEstimateAndLeaveTheMismatchAtThePelvis) {
  const HumanParams p;
  const Model m = buildHuman(p);
  const FootSoles soles = footSoles(humanAnthropometry(p));
  const Stance s = simulateStance(m, soles, 241);
  const BvhMotion b = stanceBvh(m, s);
  const double Wt = m.totalMass() * m.gravity.norm();
  const Stance fine = simulateStance(m, soles, 1921, 1.0 / 960.0);  // the same stance at 960 Hz for 2 s
  for (double gain : {1.0, 1.05}) {
    // Through the .mot text (writer -> reader), 960 Hz, 10 significant digits.
    std::stringstream io;
    writeForcePlatesMot(io, stancePlate(fine, gain));
    const ForcePlateData plates = parseForcePlates(io, "plate.mot");
    MocapOptions opt = mocapOptionsFor(p);
    opt.retarget.unit = BvhUnit::Centimeter;
    opt.plates = &plates;
    const MocapResult r = mocapInverseDynamics(m, b, opt);
    const int b0 = r.interior_begin, ni = r.interior_end - r.interior_begin;
    ASSERT_GT(ni, 150);
    ASSERT_EQ(r.feet.notes.size(), 1u);  // one loaded run of the one plate ...
    EXPECT_NE(r.feet.notes[0].find("-> r foot (nearest"), std::string::npos) << r.feet.notes[0];  // ... on the right foot
    double res2 = 0, mis2 = 0, f2 = 0;
    for (int k = b0; k < b0 + ni; ++k) {
      EXPECT_EQ(r.feet.measured[0][k], 1) << k;
      EXPECT_EQ(r.feet.measured[1][k], 0) << k;
      // The pelvis keeps exactly what the plate does not explain: external - plate.
      const Vec3 ext = r.external_force_world.row(k).transpose(), foot = r.feet.force[0].row(k).transpose();
      EXPECT_LT((r.root_force_world.row(k).transpose() - (ext - foot)).norm(), 1e-6 * Wt) << k;
      // The plate (box-averaged over the frame, smoothed like the kinematics) is the truth.
      const Vec3 truth = gain * s.W.block<1, 3>(k, 3).transpose();
      mis2 += (foot - truth).squaredNorm();
      res2 += r.root_force_world.row(k).squaredNorm();
      f2 += truth.squaredNorm();
    }
    const double res = std::sqrt(res2 / ni), mis = std::sqrt(mis2 / ni), F = std::sqrt(f2 / ni);
    std::cout << "plates x " << gain << ": plate vs truth RMS " << mis << " N, residual left at the pelvis RMS " << res
              << " N (" << res / F << " of the plate force)\n";
    EXPECT_LT(mis, 1e-3 * F);
    // A plate reading 5 % high leaves that excess (pointing down) at the pelvis: 0.05 / 1.05
    // of the plate's force; a matching plate leaves only the differentiation error.
    EXPECT_NEAR(res / F, (gain - 1.0) / gain, 1e-3);
  }
}

// The vendored walks against normal gait (moment ranges, double hump): tests/test_mocap_dynamics.cpp
// VendoredWalksGiveNormalGaitMomentsAndTheDoubleHump.

TEST(GroundReaction, SolesAndCentreOfPressure) {
  const Anthropometry A = humanAnthropometry(HumanParams{});
  const FootSoles s = footSoles(A);
  for (int f = 0; f < 2; ++f) {
    const SegmentParameters& P = A.segments[static_cast<int>(kFootSegments[f])];
    EXPECT_DOUBLE_EQ(s[f].length, P.length);
    EXPECT_NEAR(s[f].breadth, 0.055 * A.input.height, 1e-12);
    // heel at the pternion, toe at the toe tip, all on the sole plane
    EXPECT_LT((s[f].points[0] - Vec3(-A.heel_offset, 0, -A.ankle_height)).norm(), 1e-12);
    EXPECT_LT((s[f].points[3] - P.distal).norm(), 1e-12);
    for (const Vec3& x : s[f].points) EXPECT_DOUBLE_EQ(x.z(), -A.ankle_height);
    // medial ball towards the body's midline: +y on the right foot, -y on the left
    EXPECT_GT((f == 0 ? 1 : -1) * s[f].points[1].y(), 0.0);
  }
  // A force F applied at c plus a vertical couple T: the CoP and free moment come back.
  const Vec3 F(30, -20, 700), c(0.3, -0.2, 0.01);
  const double T = 4.5;
  const Force w = spatial(c.cross(F) + Vec3(0, 0, T), F);
  Vec3 cop;
  double tz;
  centreOfPressure(w, 0.01, cop, tz);
  EXPECT_LT((cop - c).norm(), 1e-12);
  EXPECT_NEAR(tz, T, 1e-12);
  centreOfPressure(spatial(Vec3(1, 2, 3), Vec3(5, 5, 0)), 0.0, cop, tz);  // no vertical load
  EXPECT_TRUE(std::isnan(cop.x()));
}

TEST(GroundReaction, BadOptionsAreClearErrors) {
  const HumanParams p;
  const Model m = buildHuman(p);
  const BvhMotion b = readBvh(test::sourcePath("data/mocap/sfu_0005_Walking001.bvh"));
  auto expectMessage = [&](const MocapOptions& o, const std::string& what) {
    try {
      mocapInverseDynamics(m, b, o);
      FAIL() << "no error for " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectMessage(MocapOptions{}, "soles");  // not set
  MocapOptions o = mocapOptionsFor(p);
  o.ground.contact_height = -1;
  expectMessage(o, "contact_height = -1");
  o = mocapOptionsFor(p);
  o.ground.friction = std::nan("");
  expectMessage(o, "friction = nan");
  o = mocapOptionsFor(p);
  o.ground.floor_z = 1e9;
  expectMessage(o, "floor_z");
  o = mocapOptionsFor(p);
  o.ground.share_weight = -1;
  expectMessage(o, "share_weight = -1");
  o = mocapOptionsFor(p);
  ForcePlateData plates;
  o.plates = &plates;
  o.ground.enabled = false;
  expectMessage(o, "enabled is false");
  o.ground.enabled = true;
  o.plate.feet = {{"nope", 0}};
  std::istringstream mot("x\nendheader\ntime\tground_force_vx\tground_force_vy\tground_force_vz\tground_force_px\t"
                         "ground_force_py\tground_force_pz\n0\t0\t700\t0\t0\t0\t0\n5\t0\t700\t0\t0\t0\t0\n");
  plates = parseForcePlates(mot, "p.mot");
  expectMessage(o, "plate \"nope\" (given a foot): no such plate; the plates are ground");
}
