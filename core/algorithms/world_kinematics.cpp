#include "core/algorithms/world_kinematics.hpp"

namespace anthrodyn {

void worldPoseVelocityStep(const Model& model, Data& data, int i, const VecX& q, const VecX& v, WorldMotion* W) {
  const int p = model.parent[i];
  const ArticulatedJointCode& code = data.joint_code[i];
  const Transform& Xt = model.Xtree[i];
  const Joint& J = model.joints[i];
  const double* qi = q.data() + model.idx_q[i];
  const double* qdi = v.data() + model.idx_v[i];
  WorldMotion& B = W[i];
  Transform& X0 = data.X0[i];
  if (p >= 0 && code.rotational) {
    const WorldMotion& P = W[p];
    if (code.tree_rotation)
      B.R.noalias() = P.R * Xt.E.transpose();  // the joint frame's axes, rotated below
    else
      B.R = P.R;
    Vec3 s[3];
    J.rotateAxes(qi, B.R, s, code.axis);
    const Vec3 d = P.R * Xt.r;
    B.w = P.w;
    for (int k = 0; k < J.nv; ++k) B.w += qdi[k] * s[k];
    B.r = P.r + d;
    B.u = P.u + P.w.cross(d);
    X0.E = B.R.transpose();
    X0.r = B.r;
    return;
  }
  // Any other joint: Joint::calc in body coordinates (RBDA Table 4.1 / 5.1's first loop). A
  // free joint needs no motion subspace: S = 1, so vJ = qd (the body twist, body coordinates).
  Transform Xj;
  Motion vJ;
  if (J.type == JointType::Free) {
    Xj = J.transform(qi);
    vJ = Eigen::Map<const Motion>(qdi);
  } else {
    MatS S;
    Motion cJ;
    J.calc(qi, qdi, Xj, S, cJ, vJ);
  }
  const Transform Xup = Xj * Xt;
  Motion vb = vJ;  // body coordinates
  if (p < 0) {
    X0 = Xup;
  } else {
    const WorldMotion& P = W[p];
    const Transform Xp(P.R.transpose(), P.r);
    X0 = Xup * Xp;
    vb += Xup.apply(spatial(Xp.E * P.w, Xp.E * P.u));  // v_i = Xup v_p + vJ
  }
  B.R = X0.E.transpose();
  B.r = X0.r;
  B.w = B.R * vb.head<3>();
  B.u = B.R * vb.tail<3>();
}

}  // namespace anthrodyn
