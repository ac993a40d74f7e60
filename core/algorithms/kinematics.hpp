// Forward kinematics: pose, velocity and acceleration of every body (RBDA sec. 4.1).
#pragma once

#include "core/multibody/data.hpp"

namespace anthrodyn {

namespace detail {

/// Revolute, universal and Euler joints (n = J.rotationAxes() > 0), without Joint::calc's
/// general path: M = the joint frame's axes in parent coordinates (Xtree's E^T), turned by the
/// joint's rotations into the child's (Joint::rotateAxes, which also gives s_k = axis k in
/// parent coordinates). Xj has no translation, so Xup = (E, Xtree.r) with E = M^T (= Xj.E
/// Xtree.E). Writes E and sc[k] = E s_k, the angular half of S's column k in child coordinates
/// (RBDA sec. 4.4; the linear half is 0); the last axis is a_{n-1} itself (R(a, q)^T a = a).
/// code: the body's Data::joint_code (cached axis codes).
EIGEN_ALWAYS_INLINE void rotationalJointAxes(const Joint& J, const Transform& Xt, const ArticulatedJointCode& code,
                                             const double* qi, Mat3& E, Vec3* sc) {
  const int n = J.rotationAxes();
  Mat3 M = Xt.E.transpose();
  Vec3 s[3];
  J.rotateAxes(qi, M, s, code.axis);
  E = M.transpose();
  for (int k = 0; k + 1 < n; ++k) sc[k] = E * s[k];
  sc[n - 1] = J.axes[n - 1];
}

/// The joint velocity and bias of a rotational joint from its S columns sc (child coordinates):
/// vJ = [w; 0] with w = sum_k qd_k sc_k, c_J = [cw; 0] with cw = sum_{k<l} qd_k qd_l sc_k x sc_l
/// (Joint::motion).
EIGEN_ALWAYS_INLINE void rotationalJointMotion(int n, const Vec3* sc, const double* qd, Vec3& w, Vec3& cw) {
  w = qd[0] * sc[0];
  cw.setZero();
  for (int k = 1; k < n; ++k) w += qd[k] * sc[k];
  for (int k = 0; k + 1 < n; ++k)
    for (int l = k + 1; l < n; ++l) cw += (qd[k] * qd[l]) * sc[k].cross(sc[l]);
}

}  // namespace detail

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
    data.c[i] += crossMotion(data.v[i], data.vJ[i]);  // c_i = c_J + v_i x vJ
    return;
  }
  data.X0[i] = Xup * data.X0[p];
  Motion& vi = data.v[i];
  vi = Xup.apply(data.v[p]) + data.vJ[i];  // v_i = Xup v_p + S qd
  Motion& ci = data.c[i];
  if (data.joint_code[i].rotational) {  // vJ = [w; 0], c_J = [cw; 0]: c_i = [cw + w_i x w; u_i x w]
    const Vec3 w = data.vJ[i].head<3>();
    ci.head<3>() += vi.head<3>().cross(w);
    ci.tail<3>() = vi.tail<3>().cross(w);
  } else {
    ci += crossMotion(vi, data.vJ[i]);  // c_i = c_J + v_i x vJ
  }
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
