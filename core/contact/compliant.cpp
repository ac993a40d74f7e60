#include "core/contact/compliant.hpp"

#include <cmath>

namespace anthrodyn {

CompliantForce compliantContactForce(const CompliantParams& p, double mu, double depth, const Vec3& n,
                                     const Vec3& v_rel) {
  CompliantForce f;
  if (!(depth > 0.0)) return f;
  const double vn = n.dot(v_rel);  // separation rate; the depth grows at d_dot = -vn
  const double elastic = p.stiffness * (p.exponent == 1.5 ? depth * std::sqrt(depth) : std::pow(depth, p.exponent));
  f.normal = std::max(0.0, elastic * (1.0 - 1.5 * p.dissipation * vn));  // Hunt & Crossley 1975
  const Vec3 vt = v_rel - vn * n;
  f.friction = (-mu * f.normal / std::sqrt(vt.squaredNorm() + p.transition_velocity * p.transition_velocity)) * vt;
  return f;
}

}  // namespace anthrodyn
