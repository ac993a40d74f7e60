#include "core/algorithms/rnea.hpp"

#include "core/algorithms/kinematics.hpp"

namespace anthrodyn {

namespace {

// RBDA Table 5.1 with a_0 = -g, so gravity needs no separate term.
void rneaPasses(const Model& model, Data& data, const VecX& q, const VecX& v, const double* qdd,
                const ExternalForces* fext, VecX& tau) {
  const Motion a0 = gravityOffset(model);
  const int N = model.nbodies();
  for (int i = 0; i < N; ++i) {
    bodyVelocityStep(model, data, i, q, v);  // Xup, X0, v_i, c_i
    const int p = model.parent[i];
    const int nvi = model.joints[i].nv;
    Motion a = data.Xup[i].apply(p < 0 ? a0 : data.a_g[p]) + data.c[i];  // a_i = Xup a_p + S qdd + c_i
    const bool rot = data.joint_code[i].rotational;  // S = [s; 0] (jointKinematics' fast path)
    if (qdd && rot) {
      const double* S = data.S[i].data();
      const double* qddi = qdd + model.idx_v[i];
      for (int k = 0; k < nvi; ++k) a.head<3>() += qddi[k] * Eigen::Map<const Vec3>(S + 6 * k);
    } else if (qdd && nvi > 0) {
      a.noalias() += data.S[i] * Eigen::Map<const VecS>(qdd + model.idx_v[i], nvi);
    }
    data.a_g[i] = a;
    const Inertia& I = model.inertia[i];
    data.f[i] = I.apply(a) + crossForce(data.v[i], I.apply(data.v[i]));
    if (fext) data.f[i] -= (*fext)[i];
  }
  for (int i = N - 1; i >= 0; --i) {
    const int nvi = model.joints[i].nv;
    // tau_i = S_i^T f_i, one dot product per DOF (fixed-size, no dynamic-product dispatch)
    // (revolute, universal, Euler: S = [s; 0], so only the moment n_i counts)
    if (data.joint_code[i].rotational) {
      const Vec3 n = data.f[i].head<3>();
      for (int k = 0; k < nvi; ++k) tau[model.idx_v[i] + k] = data.S[i].col(k).head<3>().dot(n);
    } else {
      for (int k = 0; k < nvi; ++k) tau[model.idx_v[i] + k] = data.S[i].col(k).dot(data.f[i]);
    }
    const int p = model.parent[i];
    if (p >= 0) data.f[p] += data.Xup[i].applyTransposeForce(data.f[i]);
  }
}

}  // namespace

const VecX& rnea(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& a,
                 const ExternalForces* fext) {
  rneaPasses(model, data, q, v, a.data(), fext, data.tau);
  return data.tau;
}

const VecX& biasForces(const Model& model, Data& data, const VecX& q, const VecX& v, const ExternalForces* fext) {
  rneaPasses(model, data, q, v, nullptr, fext, data.bias);
  return data.bias;
}

}  // namespace anthrodyn
