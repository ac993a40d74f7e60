#include "core/algorithms/integrators.hpp"

#include <algorithm>
#include <stdexcept>

namespace anthrodyn {

const char* integratorName(IntegratorType t) { return t == IntegratorType::RK4 ? "rk4" : "euler"; }

IntegratorType integratorFromName(const std::string& name) {
  if (name == "rk4") return IntegratorType::RK4;
  if (name == "euler") return IntegratorType::SemiImplicitEuler;
  throw std::invalid_argument("integrator \"" + name + "\": must be euler or rk4");
}

IntegratorWorkspace::IntegratorWorkspace(const Model& model)
    : q0(model.nq), v0(model.nv), qs(model.nq), vs(model.nv), u(VecX::Zero(model.nv)) {
  for (int s = 0; s < 4; ++s) {
    a[s] = VecX::Zero(model.nv);
    du[s] = VecX::Zero(model.nv);
  }
  for (int i = 0; i < model.nbodies(); ++i) {
    const Joint& J = model.joints[i];
    if (J.type == JointType::Spherical || J.type == JointType::Free) {
      runs_.push_back({i, model.idx_q[i], model.idx_v[i], 0});
      continue;
    }
    if (J.nq == 0) continue;
    Run* last = runs_.empty() ? nullptr : &runs_.back();
    if (last && last->body < 0 && last->iq + last->n == model.idx_q[i] && last->iv + last->n == model.idx_v[i])
      last->n += J.nq;
    else
      runs_.push_back({-1, model.idx_q[i], model.idx_v[i], J.nq});
  }
}

void IntegratorWorkspace::integrate(const Model& model, const VecX& q, const VecX& v, double dt, VecX& qout) const {
  for (const Run& r : runs_) {
    if (r.body >= 0) {
      model.joints[r.body].integrate(q.data() + r.iq, v.data() + r.iv, dt, qout.data() + r.iq);
      continue;
    }
    addScaledDoubles(q.data() + r.iq, v.data() + r.iv, dt, r.n, qout.data() + r.iq);  // (Joint::integrate's sums)
  }
}

void IntegratorWorkspace::dexpInv(const Model& model, const VecX& x, const VecX& xi, VecX& out) const {
  for (const Run& r : runs_) {
    if (r.body >= 0)
      model.joints[r.body].dexpInv(x.data() + r.iv, xi.data() + r.iv, out.data() + r.iv);
    else
      std::copy(xi.data() + r.iv, xi.data() + r.iv + r.n, out.data() + r.iv);
  }
}

}  // namespace anthrodyn
