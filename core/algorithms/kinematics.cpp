#include "core/algorithms/kinematics.hpp"

namespace anthrodyn {

void jointKinematics(const Model& model, Data& data, int i, const VecX& q, const double* v) {
  const ArticulatedJointCode& code = data.joint_code[i];
  if (code.rotational) {
    // Revolute, universal, Euler: the rotation chain gives Xup's E and S at once
    // (detail::rotationalJointAxes): ~480 instructions a body against ~560 for Joint::calc
    // and the Xup product (callgrind, RNEA on the human).
    const Joint& J = model.joints[i];
    const Transform& Xt = model.Xtree[i];
    const int n = J.nv;
    Mat3 E;
    Vec3 sc[3];
    detail::rotationalJointAxes(J, Xt, code, q.data() + model.idx_q[i], E, sc);
    Transform& Xup = data.Xup[i];
    Transform& Xj = data.Xj[i];
    Xup.E = E;
    Xup.r = Xt.r;
    if (code.tree_rotation)
      Xj.E.noalias() = E * Xt.E.transpose();  // Xj.E = Xup.E Xtree.E^T
    else
      Xj.E = E;
    Xj.r.setZero();
    double* S = data.S[i].data();  // 6 x n (Data sizes it): [sc_k; 0]
    for (int k = 0; k < n; ++k) {
      S[6 * k] = sc[k].x();
      S[6 * k + 1] = sc[k].y();
      S[6 * k + 2] = sc[k].z();
      S[6 * k + 3] = S[6 * k + 4] = S[6 * k + 5] = 0.0;
    }
    Motion& vJ = data.vJ[i];
    Motion& cJ = data.c[i];
    if (v) {
      Vec3 w, cw;
      detail::rotationalJointMotion(n, sc, v + model.idx_v[i], w, cw);
      vJ.head<3>() = w;
      cJ.head<3>() = cw;
    } else {
      vJ.head<3>().setZero();
      cJ.head<3>().setZero();
    }
    vJ.tail<3>().setZero();
    cJ.tail<3>().setZero();
    return;
  }
  // One pass over the joint's axes: Xj, S, c_J (into data.c for now) and vJ = S qd.
  model.joints[i].calc(q.data() + model.idx_q[i], v ? v + model.idx_v[i] : nullptr, data.Xj[i], data.S[i],
                       data.c[i], data.vJ[i]);
  // Xup = Xj Xtree = (Ej Et, rt + Et^T rj). Most joint frames are pure translations of
  // their parent frame (every joint of the anthropometric human): then Xup = (Ej, rt + rj),
  // without the 3x3 product.
  const Transform& Xt = model.Xtree[i];
  const Transform& Xj = data.Xj[i];
  if (Xt.E == Mat3::Identity()) {
    data.Xup[i].E = Xj.E;
    data.Xup[i].r = Xt.r + Xj.r;
  } else {
    data.Xup[i] = Xj * Xt;
  }
}

void forwardKinematics(const Model& model, Data& data, const VecX& q) {
  for (int i = 0; i < model.nbodies(); ++i) {
    jointKinematics(model, data, i, q, nullptr);
    const int p = model.parent[i];
    data.X0[i] = p < 0 ? data.Xup[i] : data.Xup[i] * data.X0[p];
  }
}

void forwardKinematics(const Model& model, Data& data, const VecX& q, const VecX& v) {
  for (int i = 0; i < model.nbodies(); ++i) bodyVelocityStep(model, data, i, q, v);
}

void forwardKinematics(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& a) {
  forwardKinematics(model, data, q, v);
  for (int i = 0; i < model.nbodies(); ++i) {
    const int p = model.parent[i];
    const int nvi = model.joints[i].nv;
    Motion ai = data.c[i];
    if (nvi > 0) ai.noalias() += data.S[i] * a.segment(model.idx_v[i], nvi);
    if (p >= 0) ai += data.Xup[i].apply(data.a[p]);
    data.a[i] = ai;
  }
}

Vec3 bodyPointWorld(const Data& data, int body, const Vec3& p_body) { return data.X0[body].pointInverse(p_body); }

Mat3 bodyRotationWorld(const Data& data, int body) { return data.X0[body].rotation(); }

void worldPoses(const Model& model, const Data& data, double* out) {
  for (int i = 0; i < model.nbodies(); ++i) poseToArray(data.X0[i], out + 7 * i);
}

Vec3 bodyPointVelocityWorld(const Data& data, int body, const Vec3& p_body) {
  const Motion& vb = data.v[body];
  const Vec3 vp = vb.tail<3>() + vb.head<3>().cross(p_body);  // body coordinates
  return data.X0[body].rotation() * vp;
}

}  // namespace anthrodyn
