// Retargeting BVH skeletons onto the 39-DOF human.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "core/algorithms/kinematics.hpp"
#include "core/human/human.hpp"
#include "core/mocap/retarget.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

using anthrodyn::test::kDeg;

/// A smooth random human trajectory inside the joint limits: every DOF oscillates about
/// the middle of its range with 40 % of the half-range (so no Euler joint nears gimbal
/// lock) at a random frequency of 0.3-2 Hz and phase, the root moves and turns smoothly.
MatX randomHumanTrajectory(const Model& m, int N, std::mt19937& rng) {
  MatX Q(N, m.nq);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double dt = 1.0 / 120.0;
  VecX f(m.nv), ph(m.nv);
  for (int d = 0; d < m.nv; ++d) {
    f[d] = 0.3 + 1.7 * U(rng);
    ph[d] = 6.283 * U(rng);
  }
  const Vec3 axis = Vec3(U(rng) - .5, U(rng) - .5, U(rng) - .5).normalized();
  for (int k = 0; k < N; ++k) {
    const double t = k * dt;
    VecX q = m.neutral();
    for (int d = 6; d < m.nv; ++d) {
      const double lo = m.lower[d], hi = m.upper[d];
      q[m.qIndexOfDof(d)] = 0.5 * (lo + hi) + 0.4 * (hi - lo) * std::sin(6.283 * f[d] * t + ph[d]);
    }
    const Quat r(Eigen::AngleAxisd(2.0 * std::sin(6.283 * f[0] * t + ph[0]) + 1.0, axis));
    q.segment<3>(0) = 0.3 * Vec3(std::sin(6.283 * f[3] * t), std::sin(6.283 * f[4] * t), std::sin(6.283 * f[5] * t));
    q.segment<4>(3) = r.coeffs();
    Q.row(k) = q.transpose();
  }
  return Q;
}

/// Max difference between two human trajectories on the manifold (Model::difference).
double maxDiff(const Model& m, const MatX& A, const MatX& B) {
  double e = 0;
  VecX d(m.nv);
  for (int f = 0; f < A.rows(); ++f) {
    m.difference(A.row(f).transpose(), B.row(f).transpose(), d);
    e = std::max(e, d.cwiseAbs().maxCoeff());
  }
  return e;
}

BvhMotion viaText(const BvhMotion& b) {
  std::stringstream io;
  writeBvh(io, b);
  return parseBvh(io, "roundtrip.bvh");
}

}  // namespace

TEST(Retarget, OwnSkeletonRoundTripIsExact) {
  const Model m = buildHuman(HumanParams{});
  std::mt19937 rng(11);
  const MatX Q = randomHumanTrajectory(m, 120, rng);
  const BvhMotion b = viaText(humanToBvh(m, Q, 1.0 / 120.0, BvhUnit::Centimeter));
  RetargetOptions opt;
  opt.unit = BvhUnit::Centimeter;
  const RetargetResult r = retargetBvh(b, m, opt);
  EXPECT_NEAR(r.scale, 1.0, 1e-10);
  // 12 significant digits in the text: angles to ~1e-10 deg, lengths to ~1e-10 cm.
  EXPECT_LT(maxDiff(m, Q, r.q), 1e-9);
  for (int s = 0; s < kNumSegments; ++s) EXPECT_LT(r.residual_max_deg[s], 1e-7) << segmentName(s);
  // The unit is inferred correctly from the skeleton height too, and any unit works.
  EXPECT_EQ(inferBvhUnit(b), BvhUnit::Centimeter);
  const BvhMotion bin = viaText(humanToBvh(m, Q, 1.0 / 120.0, BvhUnit::Inch));
  const RetargetResult ri = retargetBvh(bin, m);
  EXPECT_TRUE(ri.unit_inferred);
  EXPECT_EQ(ri.unit, BvhUnit::Inch);
  EXPECT_LT(maxDiff(m, Q, ri.q), 1e-9);
}

TEST(Retarget, RestPoseDoesNotMatter) {
  // Re-express the same motion on a skeleton whose rest pose is a T-pose (arms, with the
  // hands, abducted 90 deg) with thighs and shanks splayed 20 deg as CMU's (feet still
  // neutral). For the set S of re-posed joints the rest frame turns by Q: world rotation
  // R' = R Q^T for j in S, local rotations R'_j = R'_parent^T R'_j, a joint's offset turns
  // by Q if its parent is in S (so world positions are unchanged), an End Site if the joint
  // is. The world motion is the same, so the retargeted angles must be too.
  const Model m = buildHuman(HumanParams{});
  std::mt19937 rng(5);
  const MatX Q = randomHumanTrajectory(m, 60, rng);
  const BvhMotion orig = humanToBvh(m, Q, 1.0 / 120.0, BvhUnit::Centimeter);
  BvhMotion b = orig;
  // BVH coordinates: X left, Y up, Z anterior; abduction is about the anterior axis Z.
  auto rotZ = [](double deg) { return Mat3(Eigen::AngleAxisd(deg * kDeg, Vec3::UnitZ())); };
  std::vector<Mat3> Qj(b.joints.size(), Mat3::Identity());
  std::vector<bool> inS(b.joints.size(), false);
  auto repose = [&](const char* name, const Mat3& Qr) {
    const int j = b.jointIndex(name);
    ASSERT_GE(j, 0) << name;
    inS[j] = true;
    Qj[j] = Qr;
  };
  for (const char* n : {"LeftArm", "LeftForeArm", "LeftHand"}) repose(n, rotZ(90));
  for (const char* n : {"RightArm", "RightForeArm", "RightHand"}) repose(n, rotZ(-90));
  for (const char* n : {"LeftUpLeg", "LeftLeg"}) repose(n, rotZ(20));
  for (const char* n : {"RightUpLeg", "RightLeg"}) repose(n, rotZ(-20));
  for (size_t j = 0; j < b.joints.size(); ++j) {
    BvhJoint& J = b.joints[j];
    if (J.parent >= 0 && inS[J.parent]) J.offset = Qj[J.parent] * J.offset;
    if (J.has_end_site && inS[j]) J.end_site = Qj[j] * J.end_site;
  }
  std::vector<Mat3> Rw;
  std::vector<Vec3> pw;
  for (int f = 0; f < b.numFrames(); ++f) {
    orig.worldPoses(f, Rw, pw);
    for (size_t j = 0; j < b.joints.size(); ++j) {
      BvhJoint& J = b.joints[j];
      const Mat3 Rj = Rw[j] * Qj[j].transpose();
      const Mat3 Rp = J.parent < 0 ? Mat3::Identity() : Mat3(Rw[J.parent] * Qj[J.parent].transpose());
      std::string order;
      for (BvhChannel c : J.channels)
        if (std::string(bvhChannelName(c)).find("rotation") != std::string::npos) order += bvhChannelName(c)[0];
      const int col = J.channel_index + static_cast<int>(J.channels.size()) - 3;  // rotations last
      b.frames.block<1, 3>(f, col) = bvhAngles(order, Rp.transpose() * Rj).transpose();
    }
  }
  // Same world positions of every joint (sanity of the construction).
  std::vector<Mat3> R0, R1;
  std::vector<Vec3> p0, p1;
  orig.worldPoses(3, R0, p0);
  b.worldPoses(3, R1, p1);
  for (size_t j = 0; j < p0.size(); ++j) EXPECT_LT((p0[j] - p1[j]).norm(), 1e-9) << b.joints[j].name;
  // And the rest pose really differs (arms horizontal).
  std::vector<Vec3> rest;
  b.worldPoses(-1, R1, rest);
  EXPECT_NEAR(rest[b.jointIndex("LeftHand")].y(), rest[b.jointIndex("LeftArm")].y(), 1e-9);
  RetargetOptions opt;
  opt.unit = BvhUnit::Centimeter;
  const RetargetResult r = retargetBvh(viaText(b), m, opt);
  EXPECT_LT(maxDiff(m, Q, r.q), 1e-9);
}

TEST(Retarget, ProjectionOntoFewerDofsIsLeastSquares) {
  // Revolute: angle of the closest rotation about the axis; universal: Gauss-Newton
  // optimum (residual cannot be reduced by perturbing either angle).
  std::mt19937 rng(2);
  const Joint knee = Joint::revolute(Vec3::UnitY());
  const Joint wrist = Joint::universal(-Vec3::UnitY(), Vec3::UnitX());
  for (int k = 0; k < 20; ++k) {
    const Vec3 e = 0.2 * test::randomVector(rng, 3);
    const Mat3 R = so3Exp(Vec3(0, 0.8, 0) + e);
    double q[2];
    const double r = jointAnglesFromRotation(knee, R, q);
    auto resid = [&](const Joint& J, const double* x) {
      return so3Log(J.transform(x).rotation().transpose() * R).norm();
    };
    EXPECT_NEAR(r, resid(knee, q), 1e-12);
    for (double h : {-1e-4, 1e-4}) {
      double qp[1] = {q[0] + h};
      EXPECT_GE(resid(knee, qp) + 1e-12, r);
    }
    const double rw = jointAnglesFromRotation(wrist, R, q);
    for (int c = 0; c < 2; ++c)
      for (double h : {-1e-4, 1e-4}) {
        double qp[2] = {q[0], q[1]};
        qp[c] += h;
        EXPECT_GE(resid(wrist, qp) + 1e-12, rw);
      }
  }
  // A rotation the joint can represent is recovered exactly.
  double q[2];
  const double qq[2] = {0.4, -0.3};
  EXPECT_LT(jointAnglesFromRotation(wrist, wrist.transform(qq).rotation(), q), 1e-12);
  EXPECT_NEAR(q[0], 0.4, 1e-12);
  EXPECT_NEAR(q[1], -0.3, 1e-12);
}

TEST(Retarget, RealClipsGivePlausibleWalking) {
  const Model m = buildHuman(HumanParams{});
  struct Clip {
    const char* file;
    double travel_m;  // data README: distance travelled, in the clip's own size
    bool straight;
  } clips[] = {{"data/mocap/cmu_02_01_walk.bvh", 3.36, true}, {"data/mocap/pirouette.bvh", 2.2, false},
               {"data/mocap/sfu_0005_Walking001.bvh", 1.8, true}};
  Data data(m);
  for (const Clip& c : clips) {
    const BvhMotion b = readBvh(test::sourcePath(c.file));
    const RetargetResult r = retargetBvh(b, m);
    ASSERT_TRUE(r.q.allFinite()) << c.file;
    // Travel of the mid-hip point (our pelvis origin), rescaled back to the clip's size:
    // the walks go straight, so start-to-end distance; the dance turns, so the horizontal
    // path length (through 10-frame steps, to skip sway jitter).
    const int N = b.numFrames();
    const Vec3 d = (r.q.block<1, 3>(N - 1, 0) - r.q.block<1, 3>(0, 0)).transpose();
    double path = 0;
    for (int k = 10; k < N; k += 10)
      path += Eigen::Vector2d(r.q(k, 0) - r.q(k - 10, 0), r.q(k, 1) - r.q(k - 10, 1)).norm();
    const double travel = (c.straight ? Eigen::Vector2d(d.x(), d.y()).norm() : path) / r.scale;
    std::cout << c.file << ": unit " << bvhUnitName(r.unit) << (r.unit_inferred ? " (inferred)" : "") << ", BVH height "
              << r.bvh_height_m << " m, leg " << r.bvh_leg_m << " m, scale " << r.scale << ", displacement "
              << Eigen::Vector2d(d.x(), d.y()).norm() / r.scale << " m, path " << path / r.scale << " m\n  residual rms/max [deg]:";
    for (int s = 1; s < kNumSegments; ++s)
      std::cout << " " << segmentName(s) << " " << r.residual_rms_deg[s] << "/" << r.residual_max_deg[s];
    std::cout << "\n";
    EXPECT_NEAR(travel, c.travel_m, 0.15 * c.travel_m) << c.file;
    // Pelvis height stays within 25 cm of standing (root q is a displacement from it).
    EXPECT_LT(r.q.col(2).cwiseAbs().maxCoeff(), 0.25) << c.file;
    // Knees flex positively most of the time (our knee is anatomically signed).
    const int kl = m.qIndexOfDof(m.dofIndex("l_knee_flexion"));
    const double knee_max = r.q.col(kl).maxCoeff() / kDeg;
    EXPECT_GT(knee_max, 20.0) << c.file;
    EXPECT_LT(knee_max, 140.0) << c.file;
    // Every segment stays near the BVH segment: RMS residual of the 1- and 2-DOF joints
    // below 25 deg. Not the hands: our forearm has no pronation/supination DOF, so the
    // hand's twist about the forearm axis (up to ~90 deg in a palms-down dance) is
    // unrepresentable by design and only reported.
    for (int s = 0; s < kNumSegments; ++s) {
      if (s == static_cast<int>(Segment::RHand) || s == static_cast<int>(Segment::LHand)) continue;
      EXPECT_LT(r.residual_rms_deg[s], 25.0) << c.file << " " << segmentName(s);
    }
  }
}

namespace {

/// How far the human's `ours` segment origins (feet: ankles, hands: wrists) follow the
/// heights of the BVH joints `bvh` above the mid-hip point, rms over the frames [m]: the
/// vertical is the same for both (BVH y up, ours z up), whatever the map and W make of
/// left and right, so this compares the map with the file's own joint names.
double heightMismatch(const Model& m, const BvhMotion& b, const RetargetResult& r, const char* hipL, const char* hipR,
                      const std::vector<std::pair<const char*, const char*>>& ours_bvh) {
  Data d(m);
  std::vector<Mat3> R;
  std::vector<Vec3> p;
  const double s = r.scale * bvhUnitScale(r.unit);
  const int jl = b.jointIndex(hipL), jr = b.jointIndex(hipR);
  const int tl = m.bodyIndex("l_thigh"), tr = m.bodyIndex("r_thigh");
  double sum = 0.0;
  int n = 0;
  for (int f = 0; f < b.numFrames(); f += 5) {
    b.worldPoses(f, R, p);
    forwardKinematics(m, d, r.q.row(f).transpose());
    const double hip_bvh = 0.5 * (p[jl].y() + p[jr].y()) * s;
    const double hip_ours = 0.5 * (bodyPointWorld(d, tl, Vec3::Zero()).z() + bodyPointWorld(d, tr, Vec3::Zero()).z());
    for (const auto& [ours, bvh] : ours_bvh) {
      const int i = m.bodyIndex(ours), j = b.jointIndex(bvh);
      const double e = (bodyPointWorld(d, i, Vec3::Zero()).z() - hip_ours) - (p[j].y() * s - hip_bvh);
      sum += e * e;
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

}  // namespace

// The clip's Left*/Right* joints drive the human's left/right segments: the human's left
// ankle and wrist follow the heights of the file's left foot and hand (and the right the
// right), far better than the opposite side's -- which a mirrored name map (and so a
// mirrored W, the human turned about) would follow instead. The mirrored map itself is
// the negative control: run through the same check, it must fail.
TEST(Retarget, RealClipsKeepTheirSides) {
  const Model m = buildHuman(HumanParams{});
  struct Clip {
    const char* file;
    const char *hipL, *hipR, *footL, *footR, *handL, *handR;  // the file's own joint names
  } clips[] = {
      {"data/mocap/cmu_02_01_walk.bvh", "LeftUpLeg", "RightUpLeg", "LeftFoot", "RightFoot", "LeftHand", "RightHand"},
      {"data/mocap/pirouette.bvh", "lThigh", "rThigh", "lFoot", "rFoot", "lHand", "rHand"},
      {"data/mocap/sfu_0005_Walking001.bvh", "LeftUpLeg", "RightUpLeg", "LeftFoot", "RightFoot", "LeftHand",
       "RightHand"}};
  for (const Clip& c : clips) {
    const BvhMotion b = readBvh(test::sourcePath(c.file));
    const RetargetResult r = retargetBvh(b, m);
    const std::vector<std::pair<const char*, const char*>> same = {
        {"l_foot", c.footL}, {"r_foot", c.footR}, {"l_hand", c.handL}, {"r_hand", c.handR}};
    const std::vector<std::pair<const char*, const char*>> crossed = {
        {"l_foot", c.footR}, {"r_foot", c.footL}, {"l_hand", c.handR}, {"r_hand", c.handL}};
    const double e_same = heightMismatch(m, b, r, c.hipL, c.hipR, same);
    const double e_cross = heightMismatch(m, b, r, c.hipL, c.hipR, crossed);
    // The mirrored map: every left segment driven by the right joint and vice versa.
    BvhSegmentMap mirrored = r.map;
    for (auto [a, z] : {std::pair{Segment::RUpperArm, Segment::LUpperArm}, {Segment::RForearm, Segment::LForearm},
                        {Segment::RHand, Segment::LHand}, {Segment::RThigh, Segment::LThigh},
                        {Segment::RShank, Segment::LShank}, {Segment::RFoot, Segment::LFoot}})
      std::swap(mirrored[static_cast<int>(a)], mirrored[static_cast<int>(z)]);
    RetargetOptions opt;
    opt.map = &mirrored;
    const RetargetResult rm = retargetBvh(b, m, opt);
    const double e_mirror = heightMismatch(m, b, rm, c.hipL, c.hipR, same);
    std::cout << c.file << ": height mismatch same side " << e_same << " m, crossed " << e_cross
              << " m, mirrored map " << e_mirror << " m\n";
    EXPECT_LT(e_same, 0.5 * e_cross) << c.file;
    EXPECT_LT(e_same, 0.5 * e_mirror) << c.file << ": the mirrored map must fail this check";
  }
}
