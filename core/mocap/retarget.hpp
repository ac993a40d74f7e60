// Retargeting a BVH skeleton's motion onto the anthrodyn human (16 segments, 39 DOF).
//
// Method (docs/mocap.md has the full account):
//  1. Segment map: each of our segments is driven by one BVH joint (the joint whose bone is
//     that segment), found from the skeleton's tree and rest pose (core/mocap/skeleton_map.hpp:
//     any humanoid naming), or given explicitly (any subset of the segments).
//  2. World axes: BVH files are Y-up; the subject's left in the rest pose is the
//     horizontal direction from the right to the left hip joint, anterior = left x up.
//     W = [anterior; left; up] (rows, BVH coordinates) maps BVH vectors to ours (x
//     anterior, y left, z up). G_j = W R_j W^T is BVH joint j's world rotation in our axes.
//  3. Rest-pose calibration: every segment's orientation is R_i(t) = G_j(t) C_i, C_i
//     constant. Pelvis, trunk, head and feet: C_i = I (the BVH rest pose is taken to
//     stand upright and face anterior, feet neutral). Limb segments (upper arm, forearm,
//     hand, thigh, shank): C_i is the minimal-twist rotation taking our bone direction at
//     q = 0 (segment origin -> child joint; the hand uses the forearm's) onto the BVH's
//     rest bone direction, the twist fixed by keeping the segment's anterior axis as close
//     to anterior as possible. So T-poses, A-poses and CMU's splayed rest legs all map to
//     the right abduction, and a rest pose equal to ours gives C_i = I exactly.
//  4. Zero-length joints (CMU LHipJoint, LowerBack, LeftShoulder, Neck, ...) and any
//     unmapped joints between two mapped ones simply compose into G_j: our joint angles
//     come from segment world orientations, never from BVH channel values.
//  5. Joint angles from R_rel = (R_parent Xtree_rot)^T R_child: Euler joints by the
//     closed-form intrinsic angles in the joint's own axis sequence (exact); universal
//     joints (wrists, ankles) by least squares on SO(3) (Gauss-Newton on |log(R(q)^T R_rel)|
//     started from the Euler angles of the completed sequence); revolute joints (elbows,
//     knees) by the rotation about the flexion axis, theta = atan2(a . vee(R - R^T),
//     tr R - a^T R a), the least-squares angle in the Frobenius norm. The rotation the
//     joint cannot represent is reported per segment (residual_deg).
//  6. Root: pelvis orientation R_0; position so that our mid-hip point (midway between the
//     hip joint centres) lands on the BVH's, scaled. Scale: our leg (thigh + shank length)
//     over the BVH's, so stride and foot placement stay consistent with our leg length
//     (lengths in the file's unit cancel); with scale_to_subject = false the root path is
//     only converted by the unit. Angles are unwrapped frame to frame (no 2 pi jumps).
#pragma once

#include <array>
#include <string>

#include "core/human/anthropometry.hpp"
#include "core/io/bvh.hpp"
#include "core/mocap/skeleton_map.hpp"
#include "core/multibody/model.hpp"

namespace anthrodyn {

struct RetargetOptions {
  BvhUnit unit = BvhUnit::Auto;  ///< file length unit; Auto = inferBvhUnit
  bool scale_to_subject = true;  ///< scale the root path by our leg length / the BVH's
  /// Segments given explicitly (non-empty entries win; nullptr or "" = found from the
  /// skeleton by mapBvhSkeleton).
  const BvhSegmentMap* map = nullptr;
  std::string body_prefix;       ///< prefix of our body names in the model ("" for buildHuman)
};

struct RetargetResult {
  MatX q;                   ///< num_frames x nq
  double frame_time = 0.0;  ///< [s]
  BvhUnit unit = BvhUnit::Meter;
  bool unit_inferred = false;
  double bvh_height_m = 0.0;      ///< rest-pose vertical extent of the BVH skeleton [m]
  double bvh_leg_m = 0.0;         ///< BVH thigh + shank length [m]
  double scale = 1.0;             ///< our leg / BVH leg (1 if !scale_to_subject)
  BvhSegmentMap map;
  std::string map_summary;        ///< how the map was found (SkeletonMap::summary)
  Mat3 W = Mat3::Identity();      ///< BVH -> our axes
  std::array<double, kNumSegments> residual_max_deg{};  ///< max rotation the joint could not represent
  std::array<double, kNumSegments> residual_rms_deg{};
};

/// Joint angles q (per frame) of `model` (a human from buildHuman/appendHuman) that
/// reproduce the BVH segment orientations. Throws std::invalid_argument for missing
/// segments or a model that is not the human.
RetargetResult retargetBvh(const BvhMotion& motion, const Model& model, const RetargetOptions& opt = {});

/// The inverse direction, for round trips and for exporting simulations: a BVH of the
/// human's own skeleton (rest pose = our zero configuration; joints named as in the CMU
/// skeleton: Hips, Spine, Spine1, Head, RightArm, ...; End Sites on head, hands, feet at
/// twice the segment CoM) whose frames reproduce q (N x nq) exactly. Y-up, anterior = +Z,
/// left = +X; lengths in `unit`; rotation channel orders vary by joint on purpose
/// (root ZYX, trunk ZXY, arms XYZ, legs YZX) so readers must honour them.
BvhMotion humanToBvh(const Model& model, const MatX& q, double frame_time, BvhUnit unit = BvhUnit::Centimeter,
                     const std::string& body_prefix = "");

/// Joint coordinates of one joint from its relative rotation R_rel (joint frame -> child),
/// per joint type as in step 5; writes joint.nq values; returns the residual angle [rad].
double jointAnglesFromRotation(const Joint& joint, const Mat3& R_rel, double* q);

}  // namespace anthrodyn
