#include "core/algorithms/world_kinematics.hpp"

#include "core/algorithms/kinematics.hpp"

namespace anthrodyn {

void worldPoseVelocityStep(const Model& model, Data& data, int i, const VecX& q, const VecX& v, WorldMotion* W) {
  const int p = model.parent[i];
  const ArticulatedJointCode& code = data.joint_code[i];
  WorldMotion& B = W[i];
  if (p >= 0 && code.rotational) {
    const WorldMotion& P = W[p];
    const Transform& Xt = model.Xtree[i];
    const Joint& J = model.joints[i];
    const double* qdi = v.data() + model.idx_v[i];
    Mat3 R = code.tree_rotation ? Mat3(P.R * Xt.E.transpose()) : P.R;  // the joint frame's axes
    Vec3 s[3];
    J.rotateAxes(q.data() + model.idx_q[i], R, s, code.axis);
    const Vec3 d = P.R * Xt.r;
    Vec3 w = P.w;
    for (int k = 0; k < J.nv; ++k) w += qdi[k] * s[k];
    B.R = R;
    B.r = P.r + d;
    B.w = w;
    B.u = P.u + P.w.cross(d);
    Transform& X0 = data.X0[i];
    X0.E = R.transpose();
    X0.r = B.r;
    data.v[i] << X0.E * B.w, X0.E * B.u;
    return;
  }
  bodyVelocityStep(model, data, i, q, v);
  const Transform& X0 = data.X0[i];
  B.R = X0.E.transpose();
  B.r = X0.r;
  B.w = B.R * data.v[i].head<3>();
  B.u = B.R * data.v[i].tail<3>();
}

}  // namespace anthrodyn
