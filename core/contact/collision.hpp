// Narrow phase: the contact of two convex shapes, or of a shape and the ground
// (docs/contact.md "Geometry"; contact conventions in docs/conventions.md).
//
// Shapes are ellipsoids (a sphere: three equal semi-axes). Both tests are built on the
// support function of an ellipsoid with centre c, axes R (columns, world) and semi-axes a:
//     h(u) = |diag(a) R^T u|,      s(u) = c + R diag(a)^2 R^T u / h(u)
// (the extent beyond the centre along the unit direction u, and the point that attains it).
//
//  * Shape-ground, exact: the deepest point is s(-n) for the ground normal n; its height
//    above the plane is  phi = n . c - h(n) - height.
//  * Shape-shape: by the separating-axis theorem, the overlap of the two shapes along a unit
//    direction n (from A towards B) is  f(n) = n . (c_A - c_B) + h_A(n) + h_B(-n); its
//    minimum over all n is the penetration depth (> 0) when they overlap and minus their
//    distance when they are apart (the distance from the origin to the boundary of the
//    Minkowski difference A - B). f is minimised on the unit sphere by Newton's method in the
//    tangent plane (gradient and Hessian of h are closed form), from the line between the
//    centres; a local minimum is an upper bound of the depth with a valid separating normal.
//
// A contact: world point midway between the two deepest points, unit normal from the other
// surface into the first shape, depth > 0 overlapping (< 0: a gap).
#pragma once

#include "core/contact/ground.hpp"
#include "core/spatial/spatial.hpp"

namespace anthrodyn {

/// A shape placed in the world.
struct WorldShape {
  Vec3 c = Vec3::Zero();          ///< centre [m]
  Mat3 R = Mat3::Identity();      ///< principal axes (columns), world
  Vec3 a = Vec3::Zero();          ///< semi-axes [m]
  /// Q = R diag(a^2) R^T: h(u) = sqrt(u^T Q u).
  Mat3 Q() const { return R * a.cwiseAbs2().asDiagonal() * R.transpose(); }
  double support(const Vec3& u) const { return (a.asDiagonal() * (R.transpose() * u)).norm(); }
  /// World-axis half extents of the bounding box.
  Vec3 halfExtent() const;
};

struct ContactGeometry {
  Vec3 point = Vec3::Zero();   ///< world [m]
  Vec3 normal = Vec3::UnitZ(); ///< unit, world, from the other surface into the first shape
  double depth = 0.0;          ///< [m] > 0 overlapping, < 0 apart
  int iterations = 0;          ///< Newton iterations (shape-shape)
};

/// The shape against the ground (normal must be unit, checkedGround). Exact.
ContactGeometry shapeGroundContact(const WorldShape& s, const Ground& g);

/// Shapes A and B: false if they are apart by more than `margin` [m] (out untouched beyond
/// that), else true with the contact (normal into A).
bool shapeShapeContact(const WorldShape& A, const WorldShape& B, double margin, ContactGeometry& out);

}  // namespace anthrodyn
