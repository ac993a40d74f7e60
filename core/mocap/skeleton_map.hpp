// Which BVH joint drives each of our 16 segments, found from the skeleton itself (its tree
// and its rest pose), so that any humanoid BVH maps whatever its exporter called the joints.
//
// Method (docs/mocap.md section 2 has the full account; lengths in units of H, the rest
// pose's vertical extent; BVH is Y-up):
//  1. End points: End Sites, and joints without children. A childless joint whose name ends
//     in "end" or "nub" (Mixamo "HeadTop_End", SFU "L_Wrist_End", 3ds Max "Toe0Nub") is an
//     end marker: an end point, never a driver.
//  2. Legs: the end points within 0.15 H of the lowest point are feet/toes; their lowest
//     common ancestor A must have exactly two children whose subtrees hold them: the legs.
//  3. Spine: the highest end point outside the legs within 0.15 H (horizontally) of A is the
//     top of the head; the pelvis is the lowest common ancestor P of A and that end point,
//     and the spine path runs from P to it.
//  4. Arms: subtrees hanging off the spine path (or P) that reach farther than 0.25 H from
//     where they attach; exactly two are required. Smaller side branches (eyes, jaw) are
//     ignored.
//  5. Limb joints by segment lengths: along each limb's path to its farthest end point
//     (zero-length runs of joints grouped, the first joint of a group driving it), the
//     (proximal, middle, distal) joint triple minimising
//       ln^2(l1 / (a H)) + ln^2(l2 / (b H)) + ln^2(l3 / (c H)) + (max(0, w H / 2 - d) / 0.02 H)^2
//       + 0.05 (number of joints between the three, inside the two bones)
//     with l1, l2 the two bones, l3 the distal joint's distance to the limb's end and d the
//     proximal joint's horizontal distance from P, is thigh/shank/foot (a, b, c, w = 0.245,
//     0.246, 0.119, 0.0955) or upper arm/forearm/hand (0.186, 0.146, 0.108, 0.1295): Drillis
//     & Contini's stature fractions (Winter 2009, Fig. 4.1; data/anthropometry/
//     segment_lengths_from_stature.csv; c of the foot: ankle to toe tip, 0.78 of the foot).
//     The last term refuses a proximal joint nearer the midline than half the hip/shoulder
//     half-width: that tells a clavicle from an upper arm whatever they are called (CMU's
//     "LeftShoulder" is a clavicle, Biovision's is the shoulder joint), and the skipped-joint
//     cost prefers consecutive joints (a clavicle plus upper arm can match an upper arm's
//     length; twist joints inside a bone cost little against a wrong triple).
//  6. Trunk: of the spine joints up to the arms' attachment, the pair (lower, upper) whose
//     bone intervals' mid-heights (as fractions of P -> head top) are closest to our
//     middle and upper trunk's (de Leva's OMPH-XYPH and XYPH-CERV of the default male)
//     drive middle_trunk and upper_trunk; the head is the highest spine joint above them
//     whose bone (to the next spine joint or the head top) is at least 0.03 H long (so eye
//     joints and end markers on the head are not taken for it).
//  7. Left/right: anterior is the mean horizontal direction from the ankles to the toe ends,
//     left = up x anterior; each leg and arm is on the side of its proximal joint. Only if
//     the feet give no direction are names used as hints (Left/L_/l prefixes), else the
//     BVH default (facing +Z, left +X).
// When a step fails, the message says what was found and how to give the map instead.
#pragma once

#include <array>
#include <string>

#include "core/human/anthropometry.hpp"
#include "core/io/bvh.hpp"

namespace anthrodyn {

/// BVH joint driving each of our segments (index = Segment); "" = not given.
using BvhSegmentMap = std::array<std::string, kNumSegments>;

struct SkeletonMap {
  BvhSegmentMap map;
  std::string summary;  ///< one line: how it was found (legs, spine path, arms), or "given"
};

/// The map from the skeleton (steps 1-7 above). `given` entries that are not empty win over
/// what is found; if every segment is given, the skeleton is not analysed at all. Throws
/// std::invalid_argument saying what was found and how to give a map when a needed segment
/// cannot be found.
SkeletonMap mapBvhSkeleton(const BvhMotion& motion, const BvhSegmentMap& given = {});
/// mapBvhSkeleton(motion).map.
BvhSegmentMap bvhSegmentMap(const BvhMotion& motion);

/// A segment map from JSON text: an object {"<our segment>": "<BVH joint>", ...} (segment
/// names as segmentName(): pelvis, middle_trunk, ..., l_foot), any subset. Throws
/// std::invalid_argument naming `source`, the line and column for malformed JSON, unknown
/// segment names (with the valid ones), repeated segments and non-string values.
BvhSegmentMap parseSegmentMapJson(const std::string& text, const std::string& source);
BvhSegmentMap readSegmentMapJson(const std::string& path);
/// Throws naming `source` if a given (non-empty) entry is not a joint of the motion (the
/// message lists the file's joints).
void checkSegmentMap(const BvhSegmentMap& map, const BvhMotion& motion, const std::string& source);

}  // namespace anthrodyn
