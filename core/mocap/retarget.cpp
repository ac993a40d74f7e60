#include "core/mocap/retarget.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace anthrodyn {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad2Deg = 180.0 / kPi;

bool isLimb(int s) {
  switch (static_cast<Segment>(s)) {
    case Segment::RUpperArm:
    case Segment::RForearm:
    case Segment::RHand:
    case Segment::LUpperArm:
    case Segment::LForearm:
    case Segment::LHand:
    case Segment::RThigh:
    case Segment::RShank:
    case Segment::LThigh:
    case Segment::LShank: return true;
    default: return false;
  }
}

/// Segment whose proximal joint ends the bone of segment s (the hand uses its forearm's bone).
int boneChild(int s) {
  switch (static_cast<Segment>(s)) {
    case Segment::RUpperArm: return static_cast<int>(Segment::RForearm);
    case Segment::RForearm:
    case Segment::RHand: return static_cast<int>(Segment::RHand);
    case Segment::LUpperArm: return static_cast<int>(Segment::LForearm);
    case Segment::LForearm:
    case Segment::LHand: return static_cast<int>(Segment::LHand);
    case Segment::RThigh: return static_cast<int>(Segment::RShank);
    case Segment::RShank: return static_cast<int>(Segment::RFoot);
    case Segment::LThigh: return static_cast<int>(Segment::LShank);
    case Segment::LShank: return static_cast<int>(Segment::LFoot);
    default: return -1;
  }
}
/// Segment whose bone segment s borrows (hand -> forearm), else s.
int boneOwner(int s) {
  if (s == static_cast<int>(Segment::RHand)) return static_cast<int>(Segment::RForearm);
  if (s == static_cast<int>(Segment::LHand)) return static_cast<int>(Segment::LForearm);
  return s;
}

/// Frame with z = -d (pointing proximally along the bone) and x as close to +x (anterior)
/// as possible; falls back to +z-orthogonalisation if the bone points anteriorly.
Mat3 boneFrame(const Vec3& d) {
  const Vec3 z = -d.normalized();
  Vec3 x = Vec3::UnitX() - Vec3::UnitX().dot(z) * z;
  if (x.norm() < 1e-6) x = Vec3::UnitZ() - Vec3::UnitZ().dot(z) * z;
  x.normalize();
  Mat3 F;
  F << x, z.cross(x), z;
  return F;
}

double unwrapNear(double a, double ref) { return a - 2.0 * kPi * std::round((a - ref) / (2.0 * kPi)); }

Mat3 axisRot(const Vec3& a, double t) { return Eigen::AngleAxisd(t, a).toRotationMatrix(); }

}  // namespace

double jointAnglesFromRotation(const Joint& J, const Mat3& R, double* q) {
  switch (J.type) {
    case JointType::Euler: {
      const Vec3 t = intrinsicAngles(J.axes[0], J.axes[1], J.axes[2], R);
      for (int k = 0; k < 3; ++k) q[k] = t[k];
      return 0.0;
    }
    case JointType::Revolute: {
      const Vec3& a = J.axes[0];
      const Vec3 w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
      q[0] = std::atan2(a.dot(w), R.trace() - a.dot(R * a));
      return so3Log(axisRot(a, q[0]).transpose() * R).norm();
    }
    case JointType::Universal: {
      const Vec3 &a0 = J.axes[0], &a1 = J.axes[1];
      const Vec3 t = intrinsicAngles(a0, a1, a0.cross(a1), R);
      double t0 = t[0], t1 = t[1];
      // Gauss-Newton on e = log(Rm^T R): Rm(t + dt) = Rm exp([J dt]), J = [R1^T a0, a1].
      Vec3 e = Vec3::Zero();
      for (int it = 0; it < 20; ++it) {
        const Mat3 R1 = axisRot(a1, t1);
        e = so3Log((axisRot(a0, t0) * R1).transpose() * R);
        Eigen::Matrix<double, 3, 2> Jm;
        Jm << R1.transpose() * a0, a1;
        const Eigen::Vector2d d = (Jm.transpose() * Jm).ldlt().solve(Jm.transpose() * e);
        t0 += d[0];
        t1 += d[1];
        if (d.norm() < 1e-14) break;
      }
      q[0] = t0;
      q[1] = t1;
      return so3Log((axisRot(a0, t0) * axisRot(a1, t1)).transpose() * R).norm();
    }
    default:
      throw std::invalid_argument(std::string("jointAnglesFromRotation: joint type ") + jointTypeName(J.type) +
                                  ": expected euler, universal or revolute");
  }
}

RetargetResult retargetBvh(const BvhMotion& motion, const Model& model, const RetargetOptions& opt) {
  RetargetResult res;
  {
    SkeletonMap sm = mapBvhSkeleton(motion, opt.map ? *opt.map : BvhSegmentMap{});
    res.map = std::move(sm.map);
    res.map_summary = std::move(sm.summary);
  }
  checkSegmentMap(res.map, motion, "BVH segment map");
  int bvh[kNumSegments], body[kNumSegments];
  for (int s = 0; s < kNumSegments; ++s) {
    bvh[s] = motion.jointIndex(res.map[s]);
    body[s] = model.bodyIndex(opt.body_prefix + segmentName(s));
    if (body[s] < 0)
      throw std::invalid_argument(std::string("retargetBvh: model has no body \"") + opt.body_prefix + segmentName(s) +
                                  "\": expected a human from buildHuman");
  }
  if (model.joints[body[0]].type != JointType::Free)
    throw std::invalid_argument("retargetBvh: the pelvis joint must be free");
  for (int s = 1; s < kNumSegments; ++s)
    if (model.parent[body[s]] != body[segmentParent(s)])
      throw std::invalid_argument(std::string("retargetBvh: body ") + segmentName(s) + " is not a child of " +
                                  segmentName(segmentParent(s)) + ": expected the human's tree");

  // ---- units ---------------------------------------------------------------------------
  res.unit_inferred = opt.unit == BvhUnit::Auto;
  res.unit = res.unit_inferred ? inferBvhUnit(motion) : opt.unit;
  const double unit = bvhUnitScale(res.unit);
  res.frame_time = motion.frame_time;
  res.bvh_height_m = motion.restHeight() * unit;

  // ---- rest pose: axes, leg length, calibration -------------------------------------------
  std::vector<Mat3> Rw;
  std::vector<Vec3> pw;
  motion.worldPoses(-1, Rw, pw);
  const int LT = static_cast<int>(Segment::LThigh), RT = static_cast<int>(Segment::RThigh);
  Vec3 left = pw[bvh[LT]] - pw[bvh[RT]];
  left.y() = 0.0;  // BVH is Y-up
  if (left.norm() < 1e-9 * std::max(1.0, motion.restHeight()))
    throw std::invalid_argument("retargetBvh: the BVH hip joints coincide in the rest pose: cannot tell left from right");
  left.normalize();
  const Vec3 up = Vec3::UnitY(), ant = left.cross(up);
  res.W << ant.transpose(), left.transpose(), up.transpose();
  const Mat3& W = res.W;

  auto bvhLeg = [&](int thigh, int shank, int foot) {
    return (pw[bvh[shank]] - pw[bvh[thigh]]).norm() + (pw[bvh[foot]] - pw[bvh[shank]]).norm();
  };
  auto ourLeg = [&](int shank, int foot) { return model.Xtree[body[shank]].r.norm() + model.Xtree[body[foot]].r.norm(); };
  const int LS = static_cast<int>(Segment::LShank), RS = static_cast<int>(Segment::RShank);
  const int LF = static_cast<int>(Segment::LFoot), RF = static_cast<int>(Segment::RFoot);
  const double leg_units = 0.5 * (bvhLeg(LT, LS, LF) + bvhLeg(RT, RS, RF));
  res.bvh_leg_m = leg_units * unit;
  if (!(leg_units > 0.0)) throw std::invalid_argument("retargetBvh: the BVH legs have zero length");
  res.scale = opt.scale_to_subject ? 0.5 * (ourLeg(LS, LF) + ourLeg(RS, RF)) / res.bvh_leg_m : 1.0;
  const double k_len = unit * res.scale;  // metres (our model) per file unit

  Mat3 C[kNumSegments];
  for (int s = 0; s < kNumSegments; ++s) {
    C[s] = Mat3::Identity();
    if (!isLimb(s)) continue;
    const int own = boneOwner(s), child = boneChild(own);
    const Vec3 d_bvh = W * (pw[bvh[child]] - pw[bvh[own]]);
    const Vec3 d_ours = model.Xtree[body[child]].r;  // our bone in the segment frame (= world axes at q = 0)
    if (d_bvh.norm() < 1e-12 || d_ours.norm() < 1e-12)
      throw std::invalid_argument(std::string("retargetBvh: zero-length bone for segment ") + segmentName(s));
    C[s] = boneFrame(d_bvh) * boneFrame(d_ours).transpose();
  }

  // ---- per frame -------------------------------------------------------------------------
  const int N = motion.numFrames();
  res.q.setZero(N, model.nq);
  const Transform& Xroot = model.Xtree[body[0]];
  const Vec3 hmid = 0.5 * (model.Xtree[body[LT]].pointInverse(Vec3::Zero()) + model.Xtree[body[RT]].pointInverse(Vec3::Zero()));
  std::array<double, kNumSegments> sumsq{};
  Mat3 Rseg[kNumSegments];
  Quat prev_quat = Quat::Identity();
  for (int f = 0; f < N; ++f) {
    motion.worldPoses(f, Rw, pw);
    for (int s = 0; s < kNumSegments; ++s) Rseg[s] = W * Rw[bvh[s]] * W.transpose() * C[s];
    // Root: orientation, then position from the mid-hip point.
    const Mat3 Rq = Xroot.E * Rseg[0];  // R_world = Xtree_rot * R_joint, Xtree_rot = E^T
    Quat quat(Rq);
    if (f > 0 && quat.coeffs().dot(prev_quat.coeffs()) < 0) quat.coeffs() = -quat.coeffs();
    prev_quat = quat;
    const Vec3 mid_bvh = 0.5 * (pw[bvh[LT]] + pw[bvh[RT]]);
    const Vec3 p_world = k_len * (W * mid_bvh) - Rseg[0] * hmid;
    const Vec3 p_joint = Xroot.point(p_world);  // in the root's joint frame
    const int iq0 = model.idx_q[body[0]];
    res.q.block<1, 3>(f, iq0) = p_joint.transpose();
    res.q.block<1, 4>(f, iq0 + 3) = quat.coeffs().transpose();
    for (int s = 1; s < kNumSegments; ++s) {
      const int b = body[s];
      const Joint& J = model.joints[b];
      const Mat3 Rrel = (Rseg[segmentParent(s)] * model.Xtree[b].rotation()).transpose() * Rseg[s];
      double qj[3];
      const double r = jointAnglesFromRotation(J, Rrel, qj);
      if (J.type == JointType::Euler && f > 0) {
        // Tait-Bryan angles have a second solution (t0 + pi, pi - t1, t2 + pi) for the same
        // rotation; near the middle angle's +-90 deg the first one jumps. Keep the branch
        // closer to the previous frame so the angle histories stay continuous.
        const int iq = model.idx_q[b];
        const double alt[3] = {qj[0] + kPi, kPi - qj[1], qj[2] + kPi};
        double d0 = 0, d1 = 0;
        for (int c = 0; c < 3; ++c) {
          d0 += std::abs(unwrapNear(qj[c], res.q(f - 1, iq + c)) - res.q(f - 1, iq + c));
          d1 += std::abs(unwrapNear(alt[c], res.q(f - 1, iq + c)) - res.q(f - 1, iq + c));
        }
        if (d1 < d0)
          for (int c = 0; c < 3; ++c) qj[c] = alt[c];
      }
      sumsq[s] += r * r;
      res.residual_max_deg[s] = std::max(res.residual_max_deg[s], r * kRad2Deg);
      for (int k = 0; k < J.nq; ++k) {
        const int iq = model.idx_q[b] + k;
        res.q(f, iq) = f > 0 ? unwrapNear(qj[k], res.q(f - 1, iq)) : qj[k];
      }
    }
  }
  for (int s = 0; s < kNumSegments; ++s) res.residual_rms_deg[s] = N > 0 ? std::sqrt(sumsq[s] / N) * kRad2Deg : 0.0;
  if (!res.q.allFinite()) throw std::invalid_argument("retargetBvh: non-finite joint angles (degenerate BVH pose)");
  return res;
}

}  // namespace anthrodyn

namespace anthrodyn {

BvhMotion humanToBvh(const Model& model, const MatX& Q, double frame_time, BvhUnit unit, const std::string& prefix) {
  if (unit == BvhUnit::Auto) throw std::invalid_argument("humanToBvh: unit must be given (not auto)");
  if (Q.cols() != model.nq) throw std::invalid_argument("humanToBvh: q must have nq columns");
  static const char* names[kNumSegments] = {"Hips",         "Spine",     "Spine1",       "Head",
                                            "RightArm",     "RightForeArm", "RightHand", "LeftArm",
                                            "LeftForeArm",  "LeftHand",  "RightUpLeg",   "RightLeg",
                                            "RightFoot",    "LeftUpLeg", "LeftLeg",      "LeftFoot"};
  auto orderOf = [](int s) -> std::string {
    if (s == 0) return "ZYX";
    if (s <= 3) return "ZXY";
    if (s <= 9) return "XYZ";
    return "YZX";
  };
  auto channel = [](char c) {
    return c == 'X' ? BvhChannel::Xrotation : c == 'Y' ? BvhChannel::Yrotation : BvhChannel::Zrotation;
  };
  // Our axes -> BVH axes: BVH X = our y (left), Y = our z (up), Z = our x (anterior).
  Mat3 W;  // BVH -> ours (rows: anterior, left, up in BVH coordinates)
  W << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  const double k = 1.0 / bvhUnitScale(unit);
  int body[kNumSegments];
  for (int s = 0; s < kNumSegments; ++s) {
    body[s] = model.bodyIndex(prefix + segmentName(s));
    if (body[s] < 0) throw std::invalid_argument(std::string("humanToBvh: model has no body ") + prefix + segmentName(s));
  }
  BvhMotion m;
  m.frame_time = frame_time;
  for (int s = 0; s < kNumSegments; ++s) {  // Segment order is a depth-first preorder
    BvhJoint j;
    j.name = names[s];
    j.parent = s == 0 ? -1 : segmentParent(s);
    j.offset = s == 0 ? Vec3::Zero() : Vec3(k * (W.transpose() * model.Xtree[body[s]].r));
    if (s == 0)
      for (BvhChannel c : {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition}) j.channels.push_back(c);
    for (char c : orderOf(s)) j.channels.push_back(channel(c));
    j.channel_index = m.num_channels;
    m.num_channels += static_cast<int>(j.channels.size());
    const bool leaf = s == 3 || s == 6 || s == 9 || s == 12 || s == 15;
    if (leaf) {
      j.has_end_site = true;
      j.end_site = k * (W.transpose() * (2.0 * model.inertia[body[s]].com()));
    }
    m.joints.push_back(j);
  }
  const int N = static_cast<int>(Q.rows());
  m.frames.setZero(N, m.num_channels);
  for (int f = 0; f < N; ++f) {
    const VecX q = Q.row(f).transpose();
    for (int s = 0; s < kNumSegments; ++s) {
      const int b = body[s];
      const Transform Xj = model.joints[b].transform(q.data() + model.idx_q[b]);
      int col = m.joints[s].channel_index;
      Mat3 R;  // rotation of the segment relative to its BVH parent, our axes
      if (s == 0) {
        // World pose of the pelvis: X0 = Xj * Xtree.
        const Transform X0 = Xj * model.Xtree[b];
        const Vec3 p = k * (W.transpose() * X0.r);
        for (int c = 0; c < 3; ++c) m.frames(f, col++) = p[c];
        R = X0.rotation();
      } else {
        R = model.Xtree[b].rotation() * Xj.rotation();
      }
      const Vec3 ang = bvhAngles(orderOf(s), W.transpose() * R * W);
      for (int c = 0; c < 3; ++c) m.frames(f, col++) = ang[c];
    }
  }
  return m;
}

}  // namespace anthrodyn
