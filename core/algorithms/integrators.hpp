// Fixed-step integrators on the configuration manifold.
//
// Both take a forward-dynamics callable fd(q, v, qdd) (ABA, CRBA, Lagrange, hybrid...)
// and advance (q, v) by one step dt. Configurations move only through
// Model::integrate (exponential map for quaternion joints).
//
//  * Semi-implicit (symplectic) Euler:  v+ = v + dt a(q, v);  q+ = q (+) dt v+.
//  * RK4: Runge-Kutta-Munthe-Kaas of order 4. Stages live in the tangent space at q0,
//    q = q0 (+) u, with du/dt = dexp_{-u}^{-1}(v) (Model::dexpInv); on vector-space
//    joints this is classical RK4 exactly.
#pragma once

#include "core/multibody/model.hpp"
#include "core/spatial/array_ops.hpp"

namespace anthrodyn {

enum class IntegratorType { SemiImplicitEuler, RK4 };
const char* integratorName(IntegratorType t);
/// "euler" or "rk4"; throws std::invalid_argument otherwise.
IntegratorType integratorFromName(const std::string& name);

/// Stage storage, sized once from the model.
struct IntegratorWorkspace {
  explicit IntegratorWorkspace(const Model& model);
  VecX q0, v0, qs, vs, u, a[4], du[4];

  /// qout = q (+) dt v and out = dexp_{-x}^{-1}(xi): Model::integrate and Model::dexpInv bit for
  /// bit, over the runs below (for the human: 15 of 16 joints in one run), not joint by joint.
  void integrate(const Model& model, const VecX& q, const VecX& v, double dt, VecX& qout) const;
  void dexpInv(const Model& model, const VecX& x, const VecX& xi, VecX& out) const;

 private:
  /// Consecutive joints in vector spaces (revolute, prismatic, universal, Euler: nq = nv,
  /// q (+) dt v = q + v dt, dexpInv = identity) as one run of n coordinates from q index iq and
  /// v index iv; a Lie-group joint (spherical, free) as its own entry, body >= 0.
  struct Run {
    int body, iq, iv, n;
  };
  std::vector<Run> runs_;
};

template <class FD>
void stepSemiImplicitEuler(const Model& model, IntegratorWorkspace& w, VecX& q, VecX& v, double dt, FD&& fd) {
  fd(q, v, w.a[0]);
  addScaledDoubles(v.data(), w.a[0].data(), dt, model.nv, v.data());  // v += dt a
  w.integrate(model, q, v, dt, q);
}

template <class FD>
void stepRK4(const Model& model, IntegratorWorkspace& w, VecX& q, VecX& v, double dt, FD&& fd) {
  static constexpr double c[4] = {0.0, 0.5, 0.5, 1.0};
  w.q0 = q;
  w.v0 = v;
  w.u.setZero();
  for (int s = 0; s < 4; ++s) {
    if (s == 0) {
      w.qs = w.q0;
      w.vs = w.v0;
    } else {
      w.u = (c[s] * dt) * w.du[s - 1];
      addScaledDoubles(w.v0.data(), w.a[s - 1].data(), c[s] * dt, model.nv, w.vs.data());  // v0 + c dt a
      w.integrate(model, w.q0, w.u, 1.0, w.qs);
    }
    fd(w.qs, w.vs, w.a[s]);
    w.dexpInv(model, w.u, w.vs, w.du[s]);
  }
  w.u = (dt / 6.0) * (w.du[0] + 2.0 * w.du[1] + 2.0 * w.du[2] + w.du[3]);
  v = w.v0 + (dt / 6.0) * (w.a[0] + 2.0 * w.a[1] + 2.0 * w.a[2] + w.a[3]);
  w.integrate(model, w.q0, w.u, 1.0, q);
}

template <class FD>
void step(IntegratorType type, const Model& model, IntegratorWorkspace& w, VecX& q, VecX& v, double dt, FD&& fd) {
  if (type == IntegratorType::RK4)
    stepRK4(model, w, q, v, dt, fd);
  else
    stepSemiImplicitEuler(model, w, q, v, dt, fd);
}

}  // namespace anthrodyn
