// Forward kinematics: pose, velocity and acceleration of every body (RBDA sec. 4.1).
#pragma once

#include "core/multibody/data.hpp"

namespace anthrodyn {

/// Joint-local quantities of body i: Xj, S, vJ, c_J (into data.c), Xup. Used by the forward
/// pass of the body-frame recursions (forward kinematics, RNEA, CRBA, the Lagrange assembly;
/// aba and hybrid dynamics work in each tree's reference frame, aba_steps.hpp). v may be
/// nullptr (zero velocity).
void jointKinematics(const Model& model, Data& data, int i, const VecX& q, const double* v);

/// The first (root-to-leaves) pass of the body-frame recursions for body i -- RNEA, the
/// Lagrange assembly, forward kinematics (RBDA Table 5.1):
///   joint kinematics (Xj, Xup, S, vJ = S qd, c_J), X0_i = Xup_i X0_p,
///   v_i = Xup_i v_p + vJ_i,  c_i = c_J + v_i x vJ_i  (into data.c).
/// The parent's X0 and v must be current. q: nq, v: nv.
inline void bodyVelocityStep(const Model& model, Data& data, int i, const VecX& q, const VecX& v) {
  jointKinematics(model, data, i, q, v.data());
  const int p = model.parent[i];
  const Transform& Xup = data.Xup[i];
  if (p < 0) {
    data.X0[i] = Xup;
    data.v[i] = data.vJ[i];
  } else {
    data.X0[i] = Xup * data.X0[p];
    data.v[i] = Xup.apply(data.v[p]) + data.vJ[i];  // v_i = Xup v_p + S qd
  }
  data.c[i] += crossMotion(data.v[i], data.vJ[i]);  // c_i = c_J + v_i x vJ
}

/// Poses only: data.Xj, Xup, X0, S.                          q: nq
void forwardKinematics(const Model& model, Data& data, const VecX& q);
/// Poses and velocities: adds data.v, vJ, c.                 q: nq, v: nv
void forwardKinematics(const Model& model, Data& data, const VecX& q, const VecX& v);
/// Poses, velocities and accelerations: adds data.a.         q: nq, v: nv, a: nv
void forwardKinematics(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& a);

/// World position of a point given in body coordinates (after forwardKinematics).
Vec3 bodyPointWorld(const Data& data, int body, const Vec3& p_body);
/// World rotation of a body (columns = body axes in world).
Mat3 bodyRotationWorld(const Data& data, int body);
/// World pose of every body, 7 doubles each [px, py, pz, qx, qy, qz, qw] (poseToArray), into
/// out (7 nbodies), after forwardKinematics.
void worldPoses(const Model& model, const Data& data, double* out);
/// World-frame linear velocity of a body point (after forwardKinematics with v).
Vec3 bodyPointVelocityWorld(const Data& data, int body, const Vec3& p_body);

}  // namespace anthrodyn
