#include "core/contact/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace anthrodyn {

namespace {
[[noreturn]] void bad(const ContactShape& s, size_t k, const std::string& what) {
  throw std::invalid_argument("contact shape " + std::to_string(k) + " (\"" + s.name + "\"): " + what);
}
}  // namespace

void checkContactShapes(const Model& model, const ContactShapes& shapes) {
  for (size_t k = 0; k < shapes.shapes.size(); ++k) {
    const ContactShape& s = shapes.shapes[k];
    if (s.body < 0 || s.body >= model.nbodies())
      bad(s, k, "body = " + std::to_string(s.body) + ": must be in [0, " + std::to_string(model.nbodies() - 1) + "]");
    if (!s.center.allFinite()) bad(s, k, "center: must be finite");
    if (!s.axes.allFinite() || (s.axes.transpose() * s.axes - Mat3::Identity()).norm() > 1e-9 ||
        s.axes.determinant() < 0.0)
      bad(s, k, "axes: must be a rotation matrix");
    if (!s.semi_axes.allFinite() || !(s.semi_axes.minCoeff() > 0.0)) bad(s, k, "semi-axes: must be finite and > 0");
  }
  std::vector<int> feet = shapes.feet;
  std::sort(feet.begin(), feet.end());
  for (size_t k = 0; k < feet.size(); ++k) {
    if (feet[k] < 0 || feet[k] >= model.nbodies())
      throw std::invalid_argument("foot body = " + std::to_string(feet[k]) + ": must be in [0, " +
                                  std::to_string(model.nbodies() - 1) + "]");
    if (k > 0 && feet[k] == feet[k - 1])
      throw std::invalid_argument("foot body " + std::to_string(feet[k]) + " listed twice");
  }
}

ContactShapes visualContactShapes(const Model& model) {
  ContactShapes out;
  for (int b = 0; b < model.nbodies(); ++b) {
    const Visual& v = model.visuals[b];
    if (!v.present || !(v.semi_axes.minCoeff() > 0.0)) continue;
    ContactShape s;
    s.body = b;
    s.center = v.center;
    s.semi_axes = v.semi_axes;
    s.name = model.body_names[b];
    out.shapes.push_back(s);
  }
  return out;
}

std::array<FootContactSphere, 4> footContactSpheres(const Anthropometry& A, bool left) {
  const double L = A.segments[static_cast<int>(left ? Segment::LFoot : Segment::RFoot)].length;
  const double B = A.foot_breadth;
  const double r = 0.25 * B;
  const double heel = -A.heel_offset, z = -A.ankle_height + r;
  const double medial = left ? -1.0 : 1.0;  // the other foot's side
  const double ball = heel + 0.7 * L, half = 0.5 * B - r;
  return {{{"heel", Vec3(heel + r, 0.0, z), r},
           {"medial_ball", Vec3(ball, medial * half, z), r},
           {"lateral_ball", Vec3(ball, -medial * half, z), r},
           {"toe", Vec3(heel + L - r, medial * 0.25 * B, z), r}}};
}

std::array<FootContactSphere, 4> footContactPoints(const HumanParams& p, bool left) {
  return footContactSpheres(humanAnthropometry(p), left);
}

ContactShapes humanContactShapes(const Model& model, const std::vector<HumanParams>& humans) {
  const std::vector<int> roots = humanRoots(model);
  if (roots.size() != humans.size() || model.nbodies() != kHumanBodies * static_cast<int>(humans.size()))
    throw std::invalid_argument("humanContactShapes: the model has " + std::to_string(roots.size()) + " trees and " +
                                std::to_string(model.nbodies()) + " bodies, not " + std::to_string(humans.size()) +
                                " humans of " + std::to_string(kHumanBodies) + " bodies");
  ContactShapes out = visualContactShapes(model);
  for (size_t h = 0; h < humans.size(); ++h) {
    const Anthropometry A = humanAnthropometry(humans[h]);
    for (const Segment seg : {Segment::RFoot, Segment::LFoot}) {
      const int foot = roots[h] + static_cast<int>(seg);  // appendHuman adds the segments in Segment order
      out.feet.push_back(foot);
      for (ContactShape& s : out.shapes)
        if (s.body == foot) s.ground = false;  // the spheres below carry the foot on the ground
      for (const FootContactSphere& fs : footContactSpheres(A, seg == Segment::LFoot)) {
        ContactShape s;
        s.body = foot;
        s.center = fs.center;
        s.semi_axes = Vec3::Constant(fs.radius);
        s.segments = false;
        s.name = model.body_names[foot] + "/" + fs.name;
        out.shapes.push_back(s);
      }
    }
  }
  return out;
}

}  // namespace anthrodyn
