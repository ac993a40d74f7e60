// Ground culling (docs/contact.md "The stage"): which bodies' kinematics and which shapes'
// exact ground test an evaluation can skip, by bounding spheres that cannot reach the ground.
//
//  * A shape (ellipsoid, centre c, semi-axes a) lies inside the ball of radius max(a) about c:
//    its exact depth h(n) - (n . c - height) (collision.hpp) is <= max(a) - (n . c - height).
//  * A body's ground shapes and those of every descendant lie inside the ball about the body
//    origin of radius  reach_i = max( |c_k| + max(a_k) over its own ground shapes k,
//                                     |Xtree_j.r| + reach_j over its children j ),
//    as long as no joint below it translates (fixed, revolute, universal, Euler, spherical:
//    Xj.r = 0, so child j's origin sits at Xtree_j.r in the parent's coordinates whatever q).
//    A prismatic or free joint below makes the reach infinite (never culled).
//
// A ball whose centre is more than its radius + kMargin above the plane holds no point of the
// ground: every test it covers would give depth <= 0, i.e. no contact, so skipping them gives
// the same contacts and forces bit for bit. kMargin (1 um) is far beyond the rounding of
// positions of bodies within kilometres of the origin.
#pragma once

#include <vector>

#include "core/algorithms/world_kinematics.hpp"
#include "core/contact/ground.hpp"
#include "core/multibody/data.hpp"

namespace anthrodyn {

class GroundCull {
 public:
  static constexpr double kMargin = 1e-6;  ///< [m]

  /// Is the ball (centre, radius) clear of the ground (checkedGround) by more than kMargin?
  static bool clear(const Ground& g, const Vec3& centre, double radius) {
    return g.distance(centre) - radius > kMargin;
  }

  GroundCull() = default;
  /// For `model` and the balls (centre in body coordinates, radius) of its ground shapes,
  /// body[k] carrying ball k; keep: bodies always computed with their ancestors (nbodies
  /// entries or empty). Allocates.
  GroundCull(const Model& model, const std::vector<int>& body, const std::vector<Vec3>& centre,
             const std::vector<double>& radius, const std::vector<char>& keep);

  /// The poses (data.X0) and world velocities (world(i); worldPoseVelocityStep) of the bodies in order, skipping
  /// every body whose subtree ball (about its origin, placed from its parent's pose) is clear
  /// of the ground, with its descendants, and every tree without ground shapes; with
  /// keep_too the `keep` bodies and their ancestors are computed whatever their ball.
  /// reached(i): body i was computed. No allocation.
  void kinematics(const Model& model, Data& data, const VecX& q, const VecX& v, const Ground& g, bool keep_too);
  /// The same for every body (none skipped). No allocation.
  void kinematicsAll(const Model& model, Data& data, const VecX& q, const VecX& v);
  /// Every body counts as computed (the caller computed every body's pose).
  void reachAll();
  bool reached(int i) const { return reached_[i] != 0; }
  /// Body i's pose and velocity in world axes from the last kinematics (if reached).
  const WorldMotion& world(int i) const { return world_[i]; }
  /// The radius of body i's subtree ball (HUGE_VAL: a translating joint below; -HUGE_VAL: no
  /// ground shape in the subtree).
  double reach(int i) const { return reach_[i]; }
  /// The radius of the ball about body i's origin holding its own ground shapes' balls
  /// (-HUGE_VAL: none).
  double ownReach(int i) const { return own_reach_[i]; }

 private:
  std::vector<double> reach_;   ///< per body
  std::vector<double> own_reach_;  ///< per body: its own shapes only
  std::vector<char> slides_;    ///< per body: its joint translates (prismatic, free)
  std::vector<char> kept_;      ///< per body: a keep body in its subtree
  std::vector<char> reached_;   ///< per body, last kinematics()
  std::vector<WorldMotion> world_;  ///< per body: the poses and velocities in world axes
};

}  // namespace anthrodyn
