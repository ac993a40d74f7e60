// Test helpers shared by the contact tests: ground-contact spheres on one body, random grounds.
#pragma once

#include <string>
#include <vector>

#include <random>

#include "core/contact/ground.hpp"
#include "core/contact/shapes.hpp"

namespace anthrodyn::test {

/// Ground-contact spheres of radius r at the given centres (body coordinates) on one body,
/// which is also the one "foot" (its foot load sums them). Names "corner<k>".
inline ContactShapes groundSpheres(int body, const std::vector<Vec3>& centres, double r) {
  ContactShapes shapes;
  for (const Vec3& c : centres) {
    ContactShape s;
    s.body = body;
    s.center = c;
    s.semi_axes = Vec3::Constant(r);
    s.segments = false;
    s.name = "corner" + std::to_string(shapes.shapes.size());
    shapes.shapes.push_back(s);
  }
  shapes.feet = {body};
  return shapes;
}

/// A ground tilted by up to ~`tilt` rad (normal (tilt u, tilt u', 1), normalised), height in
/// [-height, height] m.
inline Ground randomGround(std::mt19937& rng, double tilt, double height) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Ground g;
  g.enabled = true;
  g.normal = Vec3(tilt * u(rng), tilt * u(rng), 1.0);
  g.height = height * u(rng);
  return checkedGround(g);
}

}  // namespace anthrodyn::test
