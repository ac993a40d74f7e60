// Compliant contact (docs/contact.md "Compliant model"): Hunt & Crossley (1975) normal force
// with smooth Coulomb friction, the model biomechanics tools use for foot-ground contact
// (e.g. OpenSim's HuntCrossleyForce / SmoothSphereHalfSpaceForce).
//
//     f_n = k d^p (1 + 3/2 c d_dot),  clamped >= 0       d: depth, d_dot = -v_n its rate
//     f_t = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2)          v_t: tangential sliding velocity
//
// so |f_t| < mu f_n always (the friction cone holds strictly) and f_t -> Coulomb's -mu f_n
// v_t/|v_t| for |v_t| >> v_s. The forces enter the dynamics as external forces (ExternalForces:
// body coordinates, about the body origin), so every forward-dynamics method and integrator
// sees them.
#pragma once

#include "core/contact/contact_settings.hpp"
#include "core/spatial/spatial.hpp"

namespace anthrodyn {

struct CompliantForce {
  double normal = 0.0;            ///< f_n [N] >= 0 along the contact normal
  Vec3 friction = Vec3::Zero();   ///< f_t [N], world, perpendicular to the normal
};

/// The force on body A at a contact with depth d [m] (no force for d <= 0), unit normal n into
/// A, friction coefficient mu, and v_rel = v_A - v_B, the velocity of A's material point
/// relative to B's (the ground's: 0) at the contact [m/s], world.
CompliantForce compliantContactForce(const CompliantParams& p, double mu, double depth, const Vec3& n,
                                     const Vec3& v_rel);

}  // namespace anthrodyn
