// Collision geometry of a model: per body a list of convex shapes (ellipsoids; a sphere is an
// ellipsoid with three equal semi-axes), given on the FULL model's bodies (the Simulator maps
// them onto the bodies of its reduced model when joints are locked). docs/contact.md "Geometry".
//
// The anthropometric human (humanContactShapes): every segment collides with the ellipsoid
// that is drawn for it (Model::visuals, the uniform ellipsoid of the segment's inertia,
// core/human/human.cpp). The foot's ellipsoid reaches 5.6 mm below the sole of the standing
// 1.75 m man (it is the inertia ellipsoid, not the foot's outline), so against the ground
// each foot uses instead four spheres placed on its sole from the foot's anthropometric
// length and breadth (footContactSpheres); the foot ellipsoid still collides with segments.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/human/human.hpp"
#include "core/multibody/model.hpp"

namespace anthrodyn {

struct ContactShape {
  int body = -1;                  ///< full-model body index
  Vec3 center = Vec3::Zero();     ///< in body coordinates [m]
  Mat3 axes = Mat3::Identity();   ///< columns: the shape's principal axes in body coordinates (a rotation)
  Vec3 semi_axes = Vec3::Zero();  ///< along those axes [m], each > 0
  bool ground = true;             ///< collides with the ground
  bool segments = true;           ///< collides with other bodies (self-collision, other humans)
  std::string name;               ///< e.g. "h0/r_foot/heel"; unique within a set
};

struct ContactShapes {
  std::vector<ContactShape> shapes;
  /// Full-model bodies reported as feet: one total ground force and centre of pressure each
  /// (Simulator::footLoads), from the ground contacts of their shapes.
  std::vector<int> feet;
};

/// Throws std::invalid_argument naming the shape and field: body out of range, a non-finite
/// value, a semi-axis <= 0, axes not a rotation (to 1e-9), a foot body out of range or twice.
void checkContactShapes(const Model& model, const ContactShapes& shapes);

/// One ellipsoid per body with a visual (Model::visuals), colliding with ground and bodies;
/// no feet. What a Simulator starts with.
ContactShapes visualContactShapes(const Model& model);

/// One sphere of a foot's ground contact set, in the foot segment frame (x anterior, y left,
/// z up; origin at the ankle joint centre, core/human/anthropometry.hpp).
struct FootContactSphere {
  const char* name;  ///< "heel", "medial_ball", "lateral_ball", "toe"
  Vec3 center;       ///< [m], foot frame
  double radius;     ///< [m]
};

/// The four ground-contact spheres of a foot, from the foot's anthropometric length L (the
/// foot segment's heel-to-toe-tip length, de Leva 1996, as the model's foot is drawn: heel
/// A.heel_offset behind the ankle, toe tip L ahead of the heel) and breadth B (0.055 H,
/// Drillis & Contini 1966 via Winter 2009 Fig. 4.1). All radii r = B/4; every sphere touches
/// the sole plane z = -A.ankle_height, so the standing human rests on all eight:
///   heel          x = heel + r,      y = 0
///   medial ball   x = heel + 0.7 L,  y = medial (B/2 - r)   (first metatarsal head)
///   lateral ball  x = heel + 0.7 L,  y = lateral (B/2 - r)  (fifth metatarsal head)
///   toe           x = heel + L - r,  y = medial B/4         (hallux)
/// B is measured across the metatarsal heads, so the balls span it; the metatarsal heads at
/// 70 % of the foot length and the radius B/4 are model choices. Medial is +y for the right
/// foot, -y for the left.
std::array<FootContactSphere, 4> footContactSpheres(const Anthropometry& A, bool left);
/// The same for a human's parameters (validated like buildHuman).
std::array<FootContactSphere, 4> footContactPoints(const HumanParams& p, bool left);

/// Shapes of a model built by buildHuman (one human) or buildScene (humans in order): every
/// segment's visual ellipsoid (the feet's: segments only) plus each foot's four spheres (ground
/// only), named "<body name>" and "<foot body name>/<sphere name>"; feet = every foot body.
/// Throws std::invalid_argument if the model's trees do not match `humans`.
ContactShapes humanContactShapes(const Model& model, const std::vector<HumanParams>& humans);

}  // namespace anthrodyn
