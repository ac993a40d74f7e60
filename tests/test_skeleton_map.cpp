// The segment map from the BVH skeleton itself (core/mocap/skeleton_map.hpp): one synthetic
// skeleton written under each exporter's naming and structure, shuffled child order, names
// that say nothing, a skeleton facing the other way, the vendored clips, what happens when
// it cannot map, and the JSON map file.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>

#include "core/algorithms/kinematics.hpp"
#include "core/human/human.hpp"
#include "core/mocap/retarget.hpp"
#include "core/mocap/skeleton_map.hpp"
#include "tests/util.hpp"

using namespace anthrodyn;

namespace {

/// Anatomical points of the default human at q = 0 in BVH axes (X left, Y up, Z anterior), cm.
struct Anatomy {
  std::map<std::string, Vec3> p;
  Anatomy() {
    const HumanParams hp;
    const Model m = buildHuman(hp);
    const Anthropometry A = humanAnthropometry(hp);
    Data d(m);
    forwardKinematics(m, d, m.neutral());
    auto bvh = [](const Vec3& x) { return Vec3(100 * x.y(), 100 * x.z(), 100 * x.x()); };
    auto origin = [&](const char* body) { return bvh(d.X0[m.bodyIndex(body)].pointInverse(Vec3::Zero())); };
    auto local = [&](const char* body, const Vec3& x) { return bvh(d.X0[m.bodyIndex(body)].pointInverse(x)); };
    p["hip"] = origin("pelvis");
    p["omph"] = origin("middle_trunk");
    p["xyph"] = origin("upper_trunk");
    p["cerv"] = origin("head");
    p["vert"] = local("head", A.segments[static_cast<int>(Segment::Head)].distal);
    for (const char* s : {"l", "r"}) {
      const std::string S = s;
      p[S + "hip"] = origin((S + "_thigh").c_str());
      p[S + "knee"] = origin((S + "_shank").c_str());
      p[S + "ankle"] = origin((S + "_foot").c_str());
      p[S + "toe"] = local((S + "_foot").c_str(), A.segments[static_cast<int>(Segment::LFoot)].distal);
      p[S + "ball"] = 0.3 * p[S + "ankle"] + 0.7 * p[S + "toe"];
      p[S + "shoulder"] = origin((S + "_upper_arm").c_str());
      p[S + "elbow"] = origin((S + "_forearm").c_str());
      p[S + "wrist"] = origin((S + "_hand").c_str());
      p[S + "fingertip"] = p[S + "wrist"] + Vec3(0, -18, 0);
      const double side = S == "l" ? 1 : -1;
      p[S + "collar"] = Vec3(side * 2.5, p[S + "shoulder"].y() - 1, p["cerv"].z());  // clavicle base, near the midline
      p[S + "eye"] = p["vert"] + Vec3(side * 3, -10, 8);
    }
  }
  const Vec3& operator[](const std::string& k) const { return p.at(k); }
};

const Anatomy& anatomy() {
  static const Anatomy a;
  return a;
}

/// A skeleton as a list of joints (name, parent name, absolute rest position [cm], optional
/// end site at an absolute position); parents listed before their children. Written as BVH
/// text with 3 rotation channels per joint (6 on the root) and two frames.
struct JointSpec {
  std::string name, parent;
  Vec3 pos;
  bool end = false;
  Vec3 end_pos = Vec3::Zero();
};
using Skeleton = std::vector<JointSpec>;

std::string bvhText(const Skeleton& sk) {
  std::ostringstream o;
  o << "HIERARCHY\n";
  int channels = 0;
  std::function<void(size_t, int)> emit = [&](size_t j, int depth) {
    const JointSpec& J = sk[j];
    const std::string ind(2 * depth, ' ');
    const Vec3 off = J.parent.empty() ? J.pos : Vec3(J.pos - std::find_if(sk.begin(), sk.end(), [&](const JointSpec& x) {
                                                            return x.name == J.parent;
                                                          })->pos);
    o << ind << (J.parent.empty() ? "ROOT " : "JOINT ") << J.name << "\n" << ind << "{\n";
    o << ind << "  OFFSET " << off.x() << " " << off.y() << " " << off.z() << "\n";
    if (J.parent.empty()) {
      o << ind << "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
      channels += 6;
    } else {
      o << ind << "  CHANNELS 3 Zrotation Xrotation Yrotation\n";
      channels += 3;
    }
    for (size_t c = 0; c < sk.size(); ++c)
      if (sk[c].parent == J.name) emit(c, depth + 1);
    if (J.end) {
      const Vec3 e = J.end_pos - J.pos;
      o << ind << "  End Site\n" << ind << "  {\n" << ind << "    OFFSET " << e.x() << " " << e.y() << " " << e.z() << "\n"
        << ind << "  }\n";
    }
    o << ind << "}\n";
  };
  emit(0, 0);
  o << "MOTION\nFrames: 2\nFrame Time: 0.0083333\n";
  for (int f = 0; f < 2; ++f) {
    for (int c = 0; c < channels; ++c) o << (c ? " " : "") << (c == 1 ? anatomy()["hip"].y() : 0.0);
    o << "\n";
  }
  return o.str();
}

BvhMotion parse(const Skeleton& sk) {
  std::istringstream in(bvhText(sk));
  return parseBvh(in, "synthetic.bvh");
}

struct Family {
  const char* name;
  Skeleton skeleton;
  BvhSegmentMap expected;
};

BvhSegmentMap mapOf(const std::map<std::string, std::string>& m) {
  BvhSegmentMap r;
  for (int s = 0; s < kNumSegments; ++s) r[s] = m.at(segmentName(s));
  return r;
}

/// The exporters' skeletons over the same anatomy.
std::vector<Family> families() {
  const Anatomy& a = anatomy();
  std::vector<Family> f;
  {  // CMU (Hahne's BVH): zero-length LHipJoint, LowerBack, Neck, LeftShoulder, FingerBase
    Skeleton s = {{"Hips", "", a["hip"]}};
    for (const char* S : {"L", "R"}) {
      const std::string side = S[0] == 'L' ? "Left" : "Right", l = S[0] == 'L' ? "l" : "r";
      s.push_back({std::string(S) + "HipJoint", "Hips", a["hip"]});
      s.push_back({side + "UpLeg", std::string(S) + "HipJoint", a[l + "hip"]});
      s.push_back({side + "Leg", side + "UpLeg", a[l + "knee"]});
      s.push_back({side + "Foot", side + "Leg", a[l + "ankle"]});
      s.push_back({side + "ToeBase", side + "Foot", a[l + "ball"], true, a[l + "toe"]});
    }
    s.push_back({"LowerBack", "Hips", a["hip"]});
    s.push_back({"Spine", "LowerBack", a["omph"]});
    s.push_back({"Spine1", "Spine", a["xyph"]});
    s.push_back({"Neck", "Spine1", a["xyph"]});
    s.push_back({"Neck1", "Neck", a["cerv"]});
    s.push_back({"Head", "Neck1", 0.5 * (a["cerv"] + a["vert"]), true, a["vert"]});
    for (const char* S : {"Left", "Right"}) {
      const std::string side = S, l = side == "Left" ? "l" : "r";
      s.push_back({side + "Shoulder", "Spine1", a["xyph"]});
      s.push_back({side + "Arm", side + "Shoulder", a[l + "shoulder"]});
      s.push_back({side + "ForeArm", side + "Arm", a[l + "elbow"]});
      s.push_back({side + "Hand", side + "ForeArm", a[l + "wrist"]});
      s.push_back({side + "FingerBase", side + "Hand", a[l + "wrist"]});
      s.push_back({side + "HandIndex1", side + "FingerBase", 0.5 * (a[l + "wrist"] + a[l + "fingertip"]), true, a[l + "fingertip"]});
      s.push_back({std::string(side == "Left" ? "L" : "R") + "Thumb", side + "FingerBase", a[l + "wrist"], true,
                   a[l + "wrist"] + Vec3(0, -5, 5)});
    }
    f.push_back({"CMU", s,
                 mapOf({{"pelvis", "Hips"}, {"middle_trunk", "Spine"}, {"upper_trunk", "Spine1"}, {"head", "Head"},
                        {"r_upper_arm", "RightArm"}, {"r_forearm", "RightForeArm"}, {"r_hand", "RightHand"},
                        {"l_upper_arm", "LeftArm"}, {"l_forearm", "LeftForeArm"}, {"l_hand", "LeftHand"},
                        {"r_thigh", "RightUpLeg"}, {"r_shank", "RightLeg"}, {"r_foot", "RightFoot"},
                        {"l_thigh", "LeftUpLeg"}, {"l_shank", "LeftLeg"}, {"l_foot", "LeftFoot"}})});
  }
  {  // Mixamo: "mixamorig:" prefix, three spine joints, clavicles with length, *_End markers
    const std::string p = "mixamorig:";
    Skeleton s = {{p + "Hips", "", a["hip"]}};
    const Vec3 spine1 = a["omph"] + 0.4 * (a["xyph"] - a["omph"]);
    s.push_back({p + "Spine", p + "Hips", a["omph"] - 0.4 * (a["omph"] - a["hip"])});
    s.push_back({p + "Spine1", p + "Spine", spine1});
    s.push_back({p + "Spine2", p + "Spine1", a["xyph"] + 0.3 * (a["cerv"] - a["xyph"])});
    s.push_back({p + "Neck", p + "Spine2", a["cerv"]});
    s.push_back({p + "Head", p + "Neck", a["cerv"] + 0.35 * (a["vert"] - a["cerv"])});
    s.push_back({p + "HeadTop_End", p + "Head", a["vert"], true, a["vert"]});
    for (const char* S : {"Left", "Right"}) {
      const std::string side = S, l = side == "Left" ? "l" : "r";
      s.push_back({p + side + "UpLeg", p + "Hips", a[l + "hip"]});
      s.push_back({p + side + "Leg", p + side + "UpLeg", a[l + "knee"]});
      s.push_back({p + side + "Foot", p + side + "Leg", a[l + "ankle"]});
      s.push_back({p + side + "ToeBase", p + side + "Foot", a[l + "ball"]});
      s.push_back({p + side + "Toe_End", p + side + "ToeBase", a[l + "toe"], true, a[l + "toe"]});
      s.push_back({p + side + "Shoulder", p + "Spine2", 0.5 * (a[l + "collar"] + a[l + "shoulder"])});
      s.push_back({p + side + "Arm", p + side + "Shoulder", a[l + "shoulder"]});
      s.push_back({p + side + "ForeArm", p + side + "Arm", a[l + "elbow"]});
      s.push_back({p + side + "Hand", p + side + "ForeArm", a[l + "wrist"]});
      for (const char* finger : {"Thumb", "Index", "Middle"}) {
        const Vec3 d = std::string(finger) == "Thumb" ? Vec3(0, -4, 4) : Vec3(0, -9, std::string(finger) == "Index" ? 2 : 0);
        s.push_back({p + side + "Hand" + finger + "1", p + side + "Hand", a[l + "wrist"] + d});
        s.push_back({p + side + "Hand" + finger + "4", p + side + "Hand" + finger + "1", a[l + "wrist"] + 2 * d, true,
                     a[l + "wrist"] + 2 * d});
      }
    }
    f.push_back({"Mixamo", s,
                 mapOf({{"pelvis", p + "Hips"}, {"middle_trunk", p + "Spine1"}, {"upper_trunk", p + "Spine2"},
                        {"head", p + "Head"}, {"r_upper_arm", p + "RightArm"}, {"r_forearm", p + "RightForeArm"},
                        {"r_hand", p + "RightHand"}, {"l_upper_arm", p + "LeftArm"}, {"l_forearm", p + "LeftForeArm"},
                        {"l_hand", p + "LeftHand"}, {"r_thigh", p + "RightUpLeg"}, {"r_shank", p + "RightLeg"},
                        {"r_foot", p + "RightFoot"}, {"l_thigh", p + "LeftUpLeg"}, {"l_shank", p + "LeftLeg"},
                        {"l_foot", p + "LeftFoot"}})});
  }
  {  // Biovision's originals: LeftHip/LeftKnee/LeftAnkle, Chest/Chest2, collar + LeftShoulder
    Skeleton s = {{"Hips", "", a["hip"]}, {"lowerback", "Hips", a["hip"]}, {"Chest", "lowerback", a["omph"]},
                  {"Chest2", "Chest", a["xyph"]}, {"Neck", "Chest2", a["cerv"]},
                  {"Head", "Neck", 0.5 * (a["cerv"] + a["vert"]), true, a["vert"]}};
    for (const char* S : {"Left", "Right"}) {
      const std::string side = S, l = side == "Left" ? "l" : "r";
      s.push_back({side + "Hip", "Hips", a[l + "hip"]});
      s.push_back({side + "Knee", side + "Hip", a[l + "knee"]});
      s.push_back({side + "Ankle", side + "Knee", a[l + "ankle"], true, a[l + "toe"]});
      s.push_back({side + "Collar", "Chest2", a[l + "collar"]});
      s.push_back({side + "Shoulder", side + "Collar", a[l + "shoulder"]});
      s.push_back({side + "Elbow", side + "Shoulder", a[l + "elbow"]});
      s.push_back({side + "Wrist", side + "Elbow", a[l + "wrist"], true, a[l + "fingertip"]});
    }
    f.push_back({"Biovision", s,
                 mapOf({{"pelvis", "Hips"}, {"middle_trunk", "Chest"}, {"upper_trunk", "Chest2"}, {"head", "Head"},
                        {"r_upper_arm", "RightShoulder"}, {"r_forearm", "RightElbow"}, {"r_hand", "RightWrist"},
                        {"l_upper_arm", "LeftShoulder"}, {"l_forearm", "LeftElbow"}, {"l_hand", "LeftWrist"},
                        {"r_thigh", "RightHip"}, {"r_shank", "RightKnee"}, {"r_foot", "RightAnkle"},
                        {"l_thigh", "LeftHip"}, {"l_shank", "LeftKnee"}, {"l_foot", "LeftAnkle"}})});
  }
  {  // three.js / Daz ("pirouette"): lButtock/lThigh/lShin, collars, eyes on the head
    Skeleton s = {{"hip", "", a["hip"]}, {"abdomen", "hip", a["omph"]}, {"chest", "abdomen", a["xyph"]},
                  {"neck", "chest", a["cerv"]}, {"head", "neck", 0.5 * (a["cerv"] + a["vert"])}};
    for (const char* S : {"l", "r"}) {
      const std::string l = S;
      s.push_back({l + "Eye", "head", a[l + "eye"], true, a[l + "eye"] + Vec3(0, 0, 1)});
      s.push_back({l + "Buttock", "hip", a[l + "hip"] + Vec3(0, 3, 1)});
      s.push_back({l + "Thigh", l + "Buttock", a[l + "hip"]});
      s.push_back({l + "Shin", l + "Thigh", a[l + "knee"]});
      s.push_back({l + "Foot", l + "Shin", a[l + "ankle"], true, a[l + "toe"]});
      s.push_back({l + "Collar", "chest", a[l + "collar"]});
      s.push_back({l + "Shldr", l + "Collar", a[l + "shoulder"]});
      s.push_back({l + "ForeArm", l + "Shldr", a[l + "elbow"]});
      s.push_back({l + "Hand", l + "ForeArm", a[l + "wrist"]});
      s.push_back({l + "Mid1", l + "Hand", 0.5 * (a[l + "wrist"] + a[l + "fingertip"]), true, a[l + "fingertip"]});
      s.push_back({l + "Thumb1", l + "Hand", a[l + "wrist"] + Vec3(0, -3, 3), true, a[l + "wrist"] + Vec3(0, -6, 6)});
    }
    f.push_back({"three.js", s,
                 mapOf({{"pelvis", "hip"}, {"middle_trunk", "abdomen"}, {"upper_trunk", "chest"}, {"head", "head"},
                        {"r_upper_arm", "rShldr"}, {"r_forearm", "rForeArm"}, {"r_hand", "rHand"},
                        {"l_upper_arm", "lShldr"}, {"l_forearm", "lForeArm"}, {"l_hand", "lHand"},
                        {"r_thigh", "rThigh"}, {"r_shank", "rShin"}, {"r_foot", "rFoot"}, {"l_thigh", "lThigh"},
                        {"l_shank", "lShin"}, {"l_foot", "lFoot"}})});
  }
  {  // SFU: clavicle joints at neck height on the midline, L_Wrist_End markers without End Site
    Skeleton s = {{"Hips", "", a["hip"]}, {"Spine", "Hips", a["hip"] + Vec3(0, 0.1, 0)}, {"Spine1", "Spine", a["xyph"]},
                  {"Neck", "Spine1", a["cerv"]}, {"Head", "Neck", 0.5 * (a["cerv"] + a["vert"]), true, a["vert"]}};
    for (const char* S : {"Left", "Right"}) {
      const std::string side = S, l = side == "Left" ? "l" : "r", m = side == "Left" ? "L" : "R";
      s.push_back({side + "UpLeg", "Hips", a[l + "hip"]});
      s.push_back({side + "Leg", side + "UpLeg", a[l + "knee"]});
      s.push_back({side + "Foot", side + "Leg", a[l + "ankle"]});
      s.push_back({side + "ToeBase", side + "Foot", a[l + "ball"], true, a[l + "toe"]});
      s.push_back({side + "Shoulder", "Spine1", Vec3(0, a["cerv"].y(), a["cerv"].z())});
      s.push_back({side + "Arm", side + "Shoulder", a[l + "shoulder"]});
      s.push_back({side + "ForeArm", side + "Arm", a[l + "elbow"]});
      s.push_back({side + "Hand", side + "ForeArm", a[l + "wrist"]});
      s.push_back({side + "HandThumb", side + "Hand", a[l + "wrist"], true, a[l + "wrist"] + Vec3(0, 0, 4)});
      s.push_back({m + "_Wrist_End", side + "Hand", a[l + "wrist"] + Vec3(0, -10, 0)});
    }
    f.push_back({"SFU", s,
                 mapOf({{"pelvis", "Hips"}, {"middle_trunk", "Spine"}, {"upper_trunk", "Spine1"}, {"head", "Head"},
                        {"r_upper_arm", "RightArm"}, {"r_forearm", "RightForeArm"}, {"r_hand", "RightHand"},
                        {"l_upper_arm", "LeftArm"}, {"l_forearm", "LeftForeArm"}, {"l_hand", "LeftHand"},
                        {"r_thigh", "RightUpLeg"}, {"r_shank", "RightLeg"}, {"r_foot", "RightFoot"},
                        {"l_thigh", "LeftUpLeg"}, {"l_shank", "LeftLeg"}, {"l_foot", "LeftFoot"}})});
  }
  return f;
}

void expectMap(const BvhSegmentMap& got, const BvhSegmentMap& want, const std::string& what) {
  for (int s = 0; s < kNumSegments; ++s) EXPECT_EQ(got[s], want[s]) << what << ": " << segmentName(s);
}


}  // namespace

TEST(SkeletonMap, EveryNamingFamilyMapsTheSameAnatomy) {
  const Model m = buildHuman(HumanParams{});
  for (const Family& f : families()) {
    const BvhMotion b = parse(f.skeleton);
    const SkeletonMap sm = mapBvhSkeleton(b);
    expectMap(sm.map, f.expected, f.name);
    EXPECT_NE(sm.summary.find("anterior from the feet"), std::string::npos) << f.name << ": " << sm.summary;
    // and the whole retargeting goes through with it
    EXPECT_NO_THROW(retargetBvh(b, m)) << f.name;
  }
}

TEST(SkeletonMap, ChildOrderAndNamesDoNotMatter) {
  for (const Family& f : families()) {
    // Children listed in the reverse order (the legs after the spine, right before left, ...).
    Skeleton rev = f.skeleton;
    // bvhText emits depth-first from the root with siblings in list order, so reversing the
    // list (root kept first) reverses every sibling order in the file.
    std::reverse(rev.begin() + 1, rev.end());
    expectMap(mapBvhSkeleton(parse(rev)).map, f.expected, std::string(f.name) + " reversed");
    // Names that say nothing (and no side): joint k is "j<k>"; the map must pick the same joints.
    Skeleton anon = f.skeleton;
    std::map<std::string, std::string> rename;
    for (size_t k = 0; k < anon.size(); ++k) rename[anon[k].name] = "j" + std::to_string(k);
    for (JointSpec& j : anon) {
      j.name = rename[j.name];
      if (!j.parent.empty()) j.parent = rename[j.parent];
    }
    // A childless *_End joint is an end marker by name; nameless, it is an ordinary leaf
    // joint, which the limb template then never picks (it needs a bone after the distal joint).
    BvhSegmentMap want;
    for (int s = 0; s < kNumSegments; ++s) want[s] = rename[f.expected[s]];
    expectMap(mapBvhSkeleton(parse(anon)).map, want, std::string(f.name) + " anonymous");
  }
}

TEST(SkeletonMap, FacingTheOtherWayKeepsLeftAndRight) {
  // The same skeleton turned 180 deg about the vertical (facing -Z, its left now at -X): the
  // feet say where anterior is, so "Left*" still maps to our left segments.
  for (const Family& f : families()) {
    Skeleton s = f.skeleton;
    for (JointSpec& j : s) {
      j.pos = Vec3(-j.pos.x(), j.pos.y(), -j.pos.z());
      j.end_pos = Vec3(-j.end_pos.x(), j.end_pos.y(), -j.end_pos.z());
    }
    expectMap(mapBvhSkeleton(parse(s)).map, f.expected, std::string(f.name) + " turned");
  }
}

TEST(SkeletonMap, VendoredClipsMapAsTheirNamesSay) {
  const std::map<std::string, std::map<std::string, std::string>> want = {
      {"data/mocap/cmu_02_01_walk.bvh",
       {{"pelvis", "Hips"}, {"middle_trunk", "Spine"}, {"upper_trunk", "Spine1"}, {"head", "Head"},
        {"r_upper_arm", "RightArm"}, {"r_forearm", "RightForeArm"}, {"r_hand", "RightHand"}, {"l_upper_arm", "LeftArm"},
        {"l_forearm", "LeftForeArm"}, {"l_hand", "LeftHand"}, {"r_thigh", "RightUpLeg"}, {"r_shank", "RightLeg"},
        {"r_foot", "RightFoot"}, {"l_thigh", "LeftUpLeg"}, {"l_shank", "LeftLeg"}, {"l_foot", "LeftFoot"}}},
      {"data/mocap/pirouette.bvh",
       {{"pelvis", "hip"}, {"middle_trunk", "abdomen"}, {"upper_trunk", "chest"}, {"head", "head"},
        {"r_upper_arm", "rShldr"}, {"r_forearm", "rForeArm"}, {"r_hand", "rHand"}, {"l_upper_arm", "lShldr"},
        {"l_forearm", "lForeArm"}, {"l_hand", "lHand"}, {"r_thigh", "rThigh"}, {"r_shank", "rShin"},
        {"r_foot", "rFoot"}, {"l_thigh", "lThigh"}, {"l_shank", "lShin"}, {"l_foot", "lFoot"}}},
      {"data/mocap/sfu_0005_Walking001.bvh",
       {{"pelvis", "Hips"}, {"middle_trunk", "Spine"}, {"upper_trunk", "Spine1"}, {"head", "Head"},
        {"r_upper_arm", "RightArm"}, {"r_forearm", "RightForeArm"}, {"r_hand", "RightHand"}, {"l_upper_arm", "LeftArm"},
        {"l_forearm", "LeftForeArm"}, {"l_hand", "LeftHand"}, {"r_thigh", "RightUpLeg"}, {"r_shank", "RightLeg"},
        {"r_foot", "RightFoot"}, {"l_thigh", "LeftUpLeg"}, {"l_shank", "LeftLeg"}, {"l_foot", "LeftFoot"}}}};
  for (const auto& w : want) expectMap(bvhSegmentMap(readBvh(test::sourcePath(w.first))), mapOf(w.second), w.first);
}

TEST(SkeletonMap, UnmappableSkeletonSaysWhatItFoundAndHowToGiveTheMap) {
  Skeleton s = families()[2].skeleton;  // Biovision, without its right arm
  s.erase(std::remove_if(s.begin(), s.end(),
                         [](const JointSpec& j) {
                           return j.name == "RightCollar" || j.name == "RightShoulder" || j.name == "RightElbow" ||
                                  j.name == "RightWrist";
                         }),
          s.end());
  const BvhMotion b = parse(s);
  const std::string msg = test::errorMessage([&] { bvhSegmentMap(b); });
  for (const char* part : {"BVH skeleton: expected exactly two arms", "Found: legs from LeftHip and RightHip",
                           "pelvis Hips", "spine Hips > lowerback > Chest > Chest2 > Neck > Head", "1 arm branch(es) LeftCollar",
                           "--map FILE.json", "r_upper_arm", "the file's joints: Hips, lowerback"})
    EXPECT_NE(msg.find(part), std::string::npos) << part << "\n" << msg;
  // A partial map does not help the analysis; the message says which segments are missing.
  BvhSegmentMap given;
  given[static_cast<int>(Segment::Head)] = "Neck";
  const std::string msg2 = test::errorMessage([&] { mapBvhSkeleton(b, given); });
  EXPECT_NE(msg2.find("the map given covers 1 of 16 segments; still missing: pelvis"), std::string::npos) << msg2;
  // A complete map is taken as it is (here: the right arm's segments on the chest).
  BvhSegmentMap full = families()[2].expected;
  for (Segment seg : {Segment::RUpperArm, Segment::RForearm, Segment::RHand}) full[static_cast<int>(seg)] = "Chest2";
  const SkeletonMap sm = mapBvhSkeleton(b, full);
  EXPECT_EQ(sm.summary, "given");
  expectMap(sm.map, full, "given");
}

TEST(SkeletonMap, GivenSegmentsOverrideTheSkeleton) {
  const Family f = families()[0];
  BvhSegmentMap given;
  given[static_cast<int>(Segment::Head)] = "Neck1";
  const SkeletonMap sm = mapBvhSkeleton(parse(f.skeleton), given);
  BvhSegmentMap want = f.expected;
  want[static_cast<int>(Segment::Head)] = "Neck1";
  expectMap(sm.map, want, "override");
  EXPECT_NE(sm.summary.find("1 segment(s) given"), std::string::npos) << sm.summary;
}

TEST(SkeletonMap, JsonMapFileErrors) {
  const BvhSegmentMap m = parseSegmentMapJson("{\"head\": \"Neck1\", \"l_foot\": \"LeftAnkle\"}", "map.json");
  EXPECT_EQ(m[static_cast<int>(Segment::Head)], "Neck1");
  EXPECT_EQ(m[static_cast<int>(Segment::LFoot)], "LeftAnkle");
  EXPECT_TRUE(m[0].empty());
  const std::pair<const char*, const char*> bad[] = {
      {"{\"head\": \"Neck1\",\n \"r_uperarm\": \"X\"}", "map.json: unknown segment \"r_uperarm\": expected one of pelvis, middle_trunk"},
      {"{\"head\": 3}", "map.json: segment head: expected the name of a BVH joint (a non-empty string), found 3"},
      {"{\"head\": \"\"}", "map.json: segment head: expected the name of a BVH joint"},
      {"{\"head\": \"A\", \"head\": \"B\"}", "map.json: segment \"head\" is given more than once"},
      {"[\"head\"]", "map.json: expected a JSON object"},
      {"{\"head\": \"A\",\n  \"pelvis\" \"B\"}", "map.json: line 2, column"},
      {"", "map.json: line 1, column 1: malformed JSON"},
  };
  for (const auto& c : bad) {
    const std::string msg = test::errorMessage([&] { parseSegmentMapJson(c.first, "map.json"); });
    EXPECT_NE(msg.find(c.second), std::string::npos) << c.first << "\n" << msg;
  }
  EXPECT_NE(test::errorMessage([] { readSegmentMapJson("/nonexistent/map.json"); }).find("cannot open"), std::string::npos);
  // Joints that the BVH does not have: named, with a hint for a case slip.
  const BvhMotion b = parse(families()[0].skeleton);
  BvhSegmentMap g;
  g[static_cast<int>(Segment::Head)] = "head";
  const std::string msg = test::errorMessage([&] { checkSegmentMap(g, b, "map.json"); });
  EXPECT_NE(msg.find("map.json: segment head -> \"head\": no such joint in the BVH (did you mean \"Head\"?)"), std::string::npos)
      << msg;
  const Model model = buildHuman(HumanParams{});
  RetargetOptions opt;
  opt.map = &g;
  EXPECT_NE(test::errorMessage([&] { retargetBvh(b, model, opt); }).find("no such joint"), std::string::npos);
}
