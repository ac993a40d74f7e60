// The ground: a half-space per scene (docs/contact.md, docs/conventions.md "Contact").
//
// Points x with n . x < height are below the ground (inside it); the surface is the plane
// n . x = height with n the unit normal pointing out of the ground (up). The default is the
// plane z = 0 with n = +z.
#pragma once

#include "core/spatial/spatial.hpp"

namespace anthrodyn {

struct Ground {
  bool enabled = false;          ///< a Simulator starts without ground; a Scene with it (scene.hpp)
  double height = 0.0;           ///< [m] offset of the plane along the normal: n . x = height
  Vec3 normal = Vec3::UnitZ();   ///< out of the ground; any non-zero length, normalised by checkedGround
  double friction = 0.8;         ///< Coulomb coefficient mu >= 0 of segment-ground contacts
  double restitution = 0.0;      ///< Newton coefficient e in [0, 1] (rigid contact model)

  /// Signed distance of a world point above the surface [m] (normal must be unit).
  double distance(const Vec3& x) const { return normal.dot(x) - height; }
};

/// g with a unit normal; throws std::invalid_argument naming the field and its range for a
/// non-finite value, friction < 0, restitution outside [0, 1] or a normal of zero length.
Ground checkedGround(const Ground& g);

}  // namespace anthrodyn
