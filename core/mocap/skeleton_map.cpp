#include "core/mocap/skeleton_map.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

namespace anthrodyn {

namespace {

// Drillis & Contini stature fractions (data/anthropometry/segment_lengths_from_stature.csv, set A).
constexpr double kThigh = 0.245, kShank = 0.246, kHipHalfWidth = 0.191 / 2;
constexpr double kAnkleToToe = 0.152 * 0.78;  // foot length less the heel behind the ankle (0.22, human.cpp)
constexpr double kUpperArm = 0.186, kForearm = 0.146, kHand = 0.108, kShoulderHalfWidth = 0.259 / 2;
constexpr double kLateralSigma = 0.02;  // tolerance of a too medial proximal joint [H]
constexpr double kSkip = 0.05;          // cost of each joint between the three chosen ones
constexpr double kFootBand = 0.15;      // end points this close to the lowest point are feet [H]
constexpr double kMidline = 0.15;       // head top: at most this far from the pelvis horizontally [H]
constexpr double kArmReach = 0.25;      // a side branch reaching farther is an arm [H]
constexpr double kHeadBone = 0.03;      // the head joint's bone is at least this long [H]

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool endsWith(const std::string& s, const std::string& e) {
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

/// +1 left, -1 right, 0 unknown, from a joint name (a "namespace:" prefix is ignored).
int sideFromName(const std::string& full) {
  const size_t colon = full.rfind(':');
  const std::string n = colon == std::string::npos ? full : full.substr(colon + 1);
  const std::string l = lower(n);
  if (l.find("left") != std::string::npos) return 1;
  if (l.find("right") != std::string::npos) return -1;
  if (n.size() >= 2) {
    const char c0 = n[0], c1 = n[1];
    const bool sep = std::isupper(static_cast<unsigned char>(c1)) || c1 == '_' || c1 == ' ' || c1 == '.';
    if ((c0 == 'l' || c0 == 'L') && sep) return 1;
    if ((c0 == 'r' || c0 == 'R') && sep) return -1;
  }
  return 0;
}

struct EndPoint {
  Vec3 x;
  int owner;
};

/// The rest-pose skeleton as a tree with end points.
struct Skeleton {
  const BvhMotion& m;
  std::vector<std::vector<int>> children;
  std::vector<Vec3> p;
  std::vector<bool> marker;
  std::vector<EndPoint> ends;
  double H = 0.0, ymin = 0.0, tol = 0.0;

  explicit Skeleton(const BvhMotion& motion) : m(motion) {
    const int n = static_cast<int>(m.joints.size());
    children.assign(n, {});
    for (int j = 0; j < n; ++j)
      if (m.joints[j].parent >= 0) children[m.joints[j].parent].push_back(j);
    std::vector<Mat3> R;
    m.worldPoses(-1, R, p);
    marker.assign(n, false);
    for (int j = 0; j < n; ++j) {
      const std::string l = lower(m.joints[j].name);
      if (children[j].empty() && !m.joints[j].has_end_site) {
        marker[j] = endsWith(l, "end") || endsWith(l, "nub");
        ends.push_back({p[j], j});
      }
      if (m.joints[j].has_end_site) {
        if (children[j].empty()) marker[j] = endsWith(l, "end") || endsWith(l, "nub");
        ends.push_back({p[j] + m.joints[j].end_site, j});
      }
    }
    double lo = 1e300, hi = -1e300;
    for (const Vec3& x : p) lo = std::min(lo, x.y()), hi = std::max(hi, x.y());
    for (const EndPoint& e : ends) lo = std::min(lo, e.x.y()), hi = std::max(hi, e.x.y());
    ymin = lo;
    H = hi - lo;
    tol = 1e-4 * H;
  }

  const std::string& name(int j) const { return m.joints[j].name; }
  bool isAncestor(int a, int b) const {  // a is b or an ancestor of b
    for (; b >= 0; b = m.joints[b].parent)
      if (b == a) return true;
    return false;
  }
  int lca(int a, int b) const {
    for (; a >= 0; a = m.joints[a].parent)
      if (isAncestor(a, b)) return a;
    return -1;
  }
  /// Joints from a (ancestor) down to b, both included.
  std::vector<int> path(int a, int b) const {
    std::vector<int> r;
    for (; b >= 0 && b != a; b = m.joints[b].parent) r.push_back(b);
    r.push_back(a);
    std::reverse(r.begin(), r.end());
    return r;
  }
  static double horizontal(const Vec3& d) { return std::hypot(d.x(), d.z()); }
};

/// A limb's joints from the segment-length template (step 5).
struct Limb {
  int proximal = -1, middle = -1, distal = -1;
  Vec3 proximal_x = Vec3::Zero(), distal_x = Vec3::Zero(), tip = Vec3::Zero();
  std::string chain;  ///< the joints along its path, for messages
};

class SkeletonMapper {
 public:
  explicit SkeletonMapper(const BvhMotion& motion) : s_(motion) {}

  SkeletonMap run() {
    if (s_.m.joints.empty()) fail("the file has no joints", "nothing");
    if (!(s_.H > 0.0)) fail("the rest pose has no height", "all joints at one height");
    findLegs();
    findSpine();
    findArms();
    Limb leg[2], arm[2];
    for (int k = 0; k < 2; ++k) {
      leg[k] = limb(legs_[k], pelvis_, kThigh, kShank, kAnkleToToe, kHipHalfWidth, "leg");
      arm[k] = limb(arms_[k].first, arms_[k].second, kUpperArm, kForearm, kHand, kShoulderHalfWidth, "arm");
    }
    // Left/right (step 7).
    Vec3 ant = Vec3::Zero();
    for (const Limb& l : leg) ant += Vec3(l.tip.x() - l.distal_x.x(), 0.0, l.tip.z() - l.distal_x.z());
    std::string side_note = "anterior from the feet";
    Vec3 left;
    if (ant.norm() > 0.02 * s_.H) {
      ant.normalize();
      left = Vec3(ant.z(), 0.0, -ant.x());  // up x anterior, up = +Y
    } else {
      const int a = sideFromName(s_.name(leg[0].proximal)), b = sideFromName(s_.name(leg[1].proximal));
      if (a != 0 && a == -b) {
        const Vec3 d = (a > 0 ? 1.0 : -1.0) * (leg[0].proximal_x - leg[1].proximal_x);
        left = Vec3(d.x(), 0.0, d.z()).normalized();
        side_note = "left/right from the hip joints' names (the feet give no direction)";
      } else {
        left = Vec3::UnitX();
        side_note = "left = +X, the BVH default (the feet give no direction and the names no side)";
      }
    }
    auto order = [&](Limb* l, const char* what) {
      const double d0 = (l[0].proximal_x - s_.p[pelvis_]).dot(left), d1 = (l[1].proximal_x - s_.p[pelvis_]).dot(left);
      if (!((d0 > 0) != (d1 > 0)) || d0 == 0.0 || d1 == 0.0)
        fail(std::string("cannot tell the left ") + what + " from the right one: both lie on the same side of the pelvis",
             found());
      if (d0 < d1) std::swap(l[0], l[1]);  // [0] = left
    };
    order(leg, "leg");
    order(arm, "arm");
    const Trunk t = trunk();

    SkeletonMap out;
    BvhSegmentMap& M = out.map;
    auto set = [&](Segment seg, int j) { M[static_cast<int>(seg)] = s_.name(j); };
    set(Segment::Pelvis, pelvis_);
    set(Segment::MiddleTrunk, t.middle);
    set(Segment::UpperTrunk, t.upper);
    set(Segment::Head, t.head);
    set(Segment::LThigh, leg[0].proximal);
    set(Segment::LShank, leg[0].middle);
    set(Segment::LFoot, leg[0].distal);
    set(Segment::RThigh, leg[1].proximal);
    set(Segment::RShank, leg[1].middle);
    set(Segment::RFoot, leg[1].distal);
    set(Segment::LUpperArm, arm[0].proximal);
    set(Segment::LForearm, arm[0].middle);
    set(Segment::LHand, arm[0].distal);
    set(Segment::RUpperArm, arm[1].proximal);
    set(Segment::RForearm, arm[1].middle);
    set(Segment::RHand, arm[1].distal);
    std::ostringstream o;
    o << "from the skeleton: pelvis " << s_.name(pelvis_) << "; spine " << spineText() << "; legs " << leg[0].chain
      << " | " << leg[1].chain << "; arms " << arm[0].chain << " | " << arm[1].chain << "; " << side_note;
    out.summary = o.str();
    return out;
  }

 private:
  struct Trunk {
    int middle, upper, head;
  };

  [[noreturn]] void fail(const std::string& what, const std::string& found_text) const {
    std::string segs;
    for (int s = 0; s < kNumSegments; ++s) segs += std::string(s ? ", " : "") + segmentName(s);
    std::string joints;
    const size_t n = s_.m.joints.size();
    for (size_t j = 0; j < std::min<size_t>(n, 80); ++j) joints += (j ? ", " : "") + s_.m.joints[j].name;
    if (n > 80) joints += ", ... (" + std::to_string(n) + " joints)";
    throw std::invalid_argument("BVH skeleton: " + what + ". Found: " + found_text +
                                ". Give the segment map instead: a JSON file {\"<segment>\": \"<BVH joint>\", ...} "
                                "(CLI: anthrodyn mocap --map FILE.json; C++: RetargetOptions::map) for the segments " +
                                segs + "; the file's joints: " + joints);
  }

  std::string found() const {
    std::ostringstream o;
    if (legs_.size() == 2)
      o << "legs from " << s_.name(legs_[0]) << " and " << s_.name(legs_[1]);
    else
      o << "no legs";
    if (pelvis_ >= 0) o << "; pelvis " << s_.name(pelvis_) << "; spine " << spineText();
    o << "; " << arms_.size() << " arm branch(es)";
    for (const auto& a : arms_) o << " " << s_.name(a.first) << " (on " << s_.name(a.second) << ")";
    return o.str();
  }

  std::string spineText() const {
    std::string t = s_.name(pelvis_);
    for (int j : spine_) t += " > " + s_.name(j);
    return t;
  }

  void findLegs() {
    std::vector<int> low;
    for (const EndPoint& e : s_.ends)
      if (e.x.y() < s_.ymin + kFootBand * s_.H) low.push_back(e.owner);
    if (low.empty()) fail("no end points near the floor (feet)", found());
    int A = low[0];
    for (int o : low) A = s_.lca(A, o);
    for (int c : s_.children[A]) {
      bool has = false;
      for (int o : low) has = has || s_.isAncestor(c, o);
      if (has) legs_.push_back(c);
    }
    if (legs_.size() != 2) {
      std::string f = "the lowest end points (feet) hang from " + std::to_string(legs_.size()) + " branch(es) of " + s_.name(A);
      legs_.clear();
      fail("expected exactly two legs", f);
    }
    legs_root_ = A;
  }

  bool inLegs(int j) const { return s_.isAncestor(legs_[0], j) || s_.isAncestor(legs_[1], j); }

  void findSpine() {
    const Vec3& a = s_.p[legs_root_];
    const EndPoint* top = nullptr;
    for (const EndPoint& e : s_.ends) {
      if (inLegs(e.owner) || Skeleton::horizontal(e.x - a) > kMidline * s_.H) continue;
      if (!top || e.x.y() > top->x.y()) top = &e;
    }
    if (!top) fail("no end point above the legs near the body's midline (head)", found());
    top_ = top->x;
    pelvis_ = s_.lca(legs_root_, top->owner);
    spine_ = s_.path(pelvis_, top->owner);
    spine_.erase(spine_.begin());
    if (spine_.empty()) fail("the head top hangs directly from the pelvis: no spine", found());
  }

  void findArms() {
    std::vector<int> on = {pelvis_};
    on.insert(on.end(), spine_.begin(), spine_.end());
    for (size_t i = 0; i < on.size(); ++i) {
      const int j = on[i];
      for (int c : s_.children[j]) {
        if (i + 1 < on.size() && c == on[i + 1]) continue;
        if (s_.isAncestor(c, legs_[0]) || s_.isAncestor(c, legs_[1])) continue;
        double reach = 0.0;
        for (const EndPoint& e : s_.ends)
          if (s_.isAncestor(c, e.owner)) reach = std::max(reach, (e.x - s_.p[j]).norm());
        for (size_t k = 0; k < s_.p.size(); ++k)
          if (s_.isAncestor(c, static_cast<int>(k))) reach = std::max(reach, (s_.p[k] - s_.p[j]).norm());
        if (reach > kArmReach * s_.H) arms_.push_back({c, j});
      }
    }
    if (arms_.size() != 2) fail("expected exactly two arms branching off the spine", found());
  }

  /// Step 5 on the subtree of c (attached at joint `at`).
  Limb limb(int top, int at, double a, double b, double c, double lateral, const char* what) const {
    const EndPoint* far = nullptr;
    for (const EndPoint& e : s_.ends)
      if (s_.isAncestor(top, e.owner) && (!far || (e.x - s_.p[at]).norm() > (far->x - s_.p[at]).norm())) far = &e;
    Limb L;
    if (!far) fail(std::string("the ") + what + " from " + s_.name(top) + " has no end point", found());
    const std::vector<int> path = s_.path(top, far->owner);
    // Groups of joints at one position: (first joint, position, all markers).
    struct G {
      int j;
      Vec3 x;
      bool marker;
    };
    std::vector<G> g;
    for (int j : path) {
      if (!g.empty() && (s_.p[j] - g.back().x).norm() < s_.tol) {
        g.back().marker = g.back().marker && s_.marker[j];
        continue;
      }
      g.push_back({j, s_.p[j], s_.marker[j]});
    }
    std::vector<Vec3> pts;
    for (const G& x : g) pts.push_back(x.x);
    if ((far->x - pts.back()).norm() > s_.tol) pts.push_back(far->x);
    for (size_t k = 0; k < path.size(); ++k) L.chain += (k ? ">" : "") + s_.name(path[k]);
    double best = 1e300;
    const int ng = static_cast<int>(g.size()), np = static_cast<int>(pts.size());
    for (int i = 0; i < ng; ++i)
      for (int j = i + 1; j < ng; ++j)
        for (int k = j + 1; k < ng && k + 1 < np; ++k) {
          if (g[i].marker || g[j].marker || g[k].marker) continue;
          const double l1 = (pts[j] - pts[i]).norm() / s_.H, l2 = (pts[k] - pts[j]).norm() / s_.H;
          const double l3 = (far->x - pts[k]).norm() / s_.H;
          const double d = Skeleton::horizontal(pts[i] - s_.p[pelvis_]) / s_.H;
          const double medial = std::max(0.0, 0.5 * lateral - d) / kLateralSigma;  // proximal joint near the midline
          const double cost = std::pow(std::log(l1 / a), 2) + std::pow(std::log(l2 / b), 2) +
                              std::pow(std::log(std::max(l3, 1e-6) / c), 2) + medial * medial +
                              kSkip * (k - i - 2);  // joints skipped inside the two bones
          if (cost < best) {
            best = cost;
            L.proximal = g[i].j;
            L.middle = g[j].j;
            L.distal = g[k].j;
            L.proximal_x = pts[i];
            L.distal_x = pts[k];
          }
        }
    if (L.proximal < 0)
      fail(std::string("the ") + what + " " + L.chain +
               " has fewer than three joints with a bone after the last (proximal, middle and distal joint)",
           found());
    L.tip = far->x;
    return L;
  }

  /// End of spine joint i's bone: the next distinct point up the spine, or the head top.
  Vec3 nextOnSpine(size_t i) const {
    for (size_t k = i + 1; k < spine_.size(); ++k)
      if ((s_.p[spine_[k]] - s_.p[spine_[i]]).norm() > s_.tol) return s_.p[spine_[k]];
    return top_;
  }

  /// Step 6.
  Trunk trunk() const {
    // Our fractions of mid-hip -> vertex (default male, de Leva): OMPH, XYPH, CERV.
    static const std::array<double, 3> ours = [] {
      const Anthropometry A = computeAnthropometry(AnthropometryInput{});
      const double z0 = A.segments[static_cast<int>(Segment::Pelvis)].joint_standing.z();
      const auto& head = A.segments[static_cast<int>(Segment::Head)];
      const double top = head.joint_standing.z() + head.distal.z() - z0;
      return std::array<double, 3>{(A.segments[static_cast<int>(Segment::MiddleTrunk)].joint_standing.z() - z0) / top,
                                   (A.segments[static_cast<int>(Segment::UpperTrunk)].joint_standing.z() - z0) / top,
                                   (head.joint_standing.z() - z0) / top};
    }();
    const double t_mid = 0.5 * (ours[0] + ours[1]), t_up = 0.5 * (ours[1] + ours[2]);
    int branch = -1;  // deepest spine index an arm attaches to
    for (const auto& a : arms_)
      for (size_t i = 0; i < spine_.size(); ++i)
        if (spine_[i] == a.second) branch = std::max(branch, static_cast<int>(i));
    if (branch < 0) fail("both arms attach to the pelvis: no trunk joint to drive the upper trunk", found());
    const double y0 = s_.p[pelvis_].y(), span = top_.y() - y0;
    if (!(span > 0)) fail("the head top is not above the pelvis", found());
    auto frac = [&](double y) { return (y - y0) / span; };
    // Candidate i: its bone runs from its position to the next distinct point up the spine.
    std::vector<int> cand;
    std::vector<double> mid;
    for (int i = 0; i <= branch; ++i) {
      const int j = spine_[i];
      if (s_.marker[j]) continue;
      cand.push_back(i);
      mid.push_back(0.5 * (frac(s_.p[j].y()) + frac(nextOnSpine(i).y())));
    }
    if (cand.empty()) fail("no spine joint below the arms", found());
    int im = 0, iu = 0;
    if (cand.size() > 1) {
      double best = 1e300;
      for (size_t a = 0; a < cand.size(); ++a)
        for (size_t b = a + 1; b < cand.size(); ++b) {
          const double c = std::abs(mid[a] - t_mid) + std::abs(mid[b] - t_up);
          if (c < best) best = c, im = static_cast<int>(a), iu = static_cast<int>(b);
        }
    }
    Trunk t{spine_[cand[im]], spine_[cand[iu]], -1};
    for (size_t k = cand[iu] + 1; k < spine_.size(); ++k) {
      const int j = spine_[k];
      if (!s_.marker[j] && (nextOnSpine(k) - s_.p[j]).norm() >= kHeadBone * s_.H) t.head = j;
    }
    if (t.head < 0) fail("no head joint (with a bone) above the upper trunk joint " + s_.name(t.upper), found());
    return t;
  }

  Skeleton s_;
  std::vector<int> legs_;
  int legs_root_ = -1, pelvis_ = -1;
  std::vector<int> spine_;
  Vec3 top_ = Vec3::Zero();
  std::vector<std::pair<int, int>> arms_;  ///< (subtree root, spine joint it hangs from)
};

int segmentFromName(const std::string& n) {
  for (int s = 0; s < kNumSegments; ++s)
    if (n == segmentName(s)) return s;
  return -1;
}

std::string segmentList() {
  std::string r;
  for (int s = 0; s < kNumSegments; ++s) r += std::string(s ? ", " : "") + segmentName(s);
  return r;
}

}  // namespace

SkeletonMap mapBvhSkeleton(const BvhMotion& motion, const BvhSegmentMap& given) {
  int n_given = 0;
  std::string missing;
  for (int s = 0; s < kNumSegments; ++s) {
    if (!given[s].empty())
      ++n_given;
    else
      missing += std::string(missing.empty() ? "" : ", ") + segmentName(s);
  }
  if (n_given == kNumSegments) return {given, "given"};
  SkeletonMap r;
  try {
    r = SkeletonMapper(motion).run();
  } catch (const std::invalid_argument& e) {
    if (n_given == 0) throw;
    throw std::invalid_argument(std::string(e.what()) + " (the map given covers " + std::to_string(n_given) +
                                " of 16 segments; still missing: " + missing + ")");
  }
  for (int s = 0; s < kNumSegments; ++s)
    if (!given[s].empty()) r.map[s] = given[s];
  if (n_given > 0) r.summary += "; " + std::to_string(n_given) + " segment(s) given";
  return r;
}

BvhSegmentMap bvhSegmentMap(const BvhMotion& motion) { return mapBvhSkeleton(motion).map; }

BvhSegmentMap parseSegmentMapJson(const std::string& text, const std::string& source) {
  using nlohmann::json;
  std::set<std::string> keys;
  std::string repeated;
  json j;
  try {
    j = json::parse(text, [&](int depth, json::parse_event_t ev, json& parsed) {
      if (ev == json::parse_event_t::key && depth == 1 && parsed.is_string()) {
        const std::string k = parsed.get<std::string>();
        if (!keys.insert(k).second && repeated.empty()) repeated = k;
      }
      return true;
    });
  } catch (const json::parse_error& e) {
    // Byte offset -> line and column for the message.
    const size_t at = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    int line = 1, col = 1;
    for (size_t i = 0; i < at; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    const size_t p = what.find("syntax error");
    throw std::invalid_argument(source + ": line " + std::to_string(line) + ", column " + std::to_string(col) +
                                ": malformed JSON (" + (p == std::string::npos ? what : what.substr(p)) + ")");
  }
  if (!j.is_object())
    throw std::invalid_argument(source + ": expected a JSON object {\"<segment>\": \"<BVH joint>\", ...}, found " +
                                std::string(j.type_name()));
  if (!repeated.empty()) throw std::invalid_argument(source + ": segment \"" + repeated + "\" is given more than once");
  BvhSegmentMap m;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const int s = segmentFromName(it.key());
    if (s < 0)
      throw std::invalid_argument(source + ": unknown segment \"" + it.key() + "\": expected one of " + segmentList());
    if (!it.value().is_string() || it.value().get<std::string>().empty())
      throw std::invalid_argument(source + ": segment " + it.key() + ": expected the name of a BVH joint (a non-empty string), found " +
                                  it.value().dump());
    m[s] = it.value().get<std::string>();
  }
  return m;
}

BvhSegmentMap readSegmentMapJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("segment map \"" + path + "\": cannot open (missing or unreadable)");
  std::ostringstream s;
  s << in.rdbuf();
  return parseSegmentMapJson(s.str(), path);
}

void checkSegmentMap(const BvhSegmentMap& map, const BvhMotion& motion, const std::string& source) {
  for (int s = 0; s < kNumSegments; ++s) {
    if (map[s].empty() || motion.jointIndex(map[s]) >= 0) continue;
    std::string hint, joints;
    for (size_t j = 0; j < motion.joints.size(); ++j) {
      joints += (j ? ", " : "") + motion.joints[j].name;
      if (lower(motion.joints[j].name) == lower(map[s])) hint = " (did you mean \"" + motion.joints[j].name + "\"?)";
    }
    throw std::invalid_argument(source + ": segment " + segmentName(s) + " -> \"" + map[s] + "\": no such joint in the BVH" +
                                hint + "; its joints: " + joints);
  }
}

}  // namespace anthrodyn
