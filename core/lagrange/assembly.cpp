// Assembly of the Lagrange system at a state: each joint's rows C^T (a_i - Xup a_p) = r_i,
// the applied forces, and the extra constraint rows -- from reduced coordinates
// (forwardDynamics) or from body states (assembleMaximal, the maximal-coordinate path).
#include "core/lagrange/lagrange.hpp"

#include "core/algorithms/kinematics.hpp"

namespace anthrodyn {

// Kinematics of body i at (q, v) (RBDA Table 5.1, first loop): Xup, v_i = Xup v_p + vJ,
// c_i = c_J + v_i x vJ, the gravity offset g_i, X0 when extra rows need it, and the bases of
// universal and Euler joints at S(q) (S itself only for joints without rotation axes). Parent first.
void LagrangeDynamics::bodyKinematics(const Model& model, int i, const VecX& q, const VecX& v) {
  const Joint& J = model.joints[i];
  const int p = parent_[i];
  const double* qi = q.data() + model.idx_q[i];
  const double* qdi = v.data() + model.idx_v[i];
  Transform& Xup = data_.Xup[i];
  Motion& vi = data_.v[i];
  Motion& ci = data_.c[i];
  Vec3& gi = w_->g(i);
  const int n = J.rotationAxes();
  if (n > 0) {
    // Revolute, universal, Euler: Xup = (E, r_tree) and S's columns [sc_k; 0] from the rotation
    // chain, vJ = [w; 0], c_J = [cJ; 0] -- the routines jointKinematics uses (kinematics.hpp).
    const Transform& Xt = model.Xtree[i];
    Mat3 E;
    Vec3 sc[3];
    detail::rotationalJointAxes(J, Xt, data_.joint_code[i], qi, E, sc);
    Xup.E = E;
    Xup.r = Xt.r;
    // S itself is not stored: the S(q)-dependent bases are all the call needs of it.
    if (n > 1) updateRotationalBases(n, sc, F_[i], Tconst_[i]);
    Vec3 w, cJ;
    detail::rotationalJointMotion(n, sc, qdi, w, cJ);
    if (p < 0) {  // v = vJ, c = c_J (vJ x vJ = 0)
      vi.head<3>() = w;
      vi.tail<3>().setZero();
      ci.head<3>() = cJ;
      ci.tail<3>().setZero();
      gi = E * a0_.tail<3>();
    } else {
      const Vec3 wp = data_.v[p].head<3>();
      const Vec3 wi = E * wp + w;
      const Vec3 ui = E * (data_.v[p].tail<3>() - Xt.r.cross(wp));
      vi.head<3>() = wi;
      vi.tail<3>() = ui;
      ci.head<3>() = cJ + wi.cross(w);  // c_J + v x vJ
      ci.tail<3>() = ui.cross(w);
      gi = E * w_->g(p);
    }
  } else {
    jointKinematics(model, data_, i, q, v.data());  // Xj, Xup, S, vJ, c_J into c
    if (p < 0) {
      vi = data_.vJ[i];
      gi = Xup.E * a0_.tail<3>();
    } else {
      vi = Xup.apply(data_.v[p]) + data_.vJ[i];
      gi = Xup.E * w_->g(p);
    }
    ci += crossMotion(vi, data_.vJ[i]);
  }
  if (l_ > 0) data_.X0[i] = p < 0 ? Xup : Xup * data_.X0[p];
}

// Needs data_.Xup, c (= c_J + v x vJ), v and g_ of body i and the bases F_i, T_i at S(q).
void LagrangeDynamics::assembleBody(const Model& model, int i, const VecX& tau, const ExternalForces* fext) {
  const Joint& J = model.joints[i];
  const int p = parent_[i];
  const int nvi = J.nv, iv = model.idx_v[i];
  // Bases: constant for revolute/prismatic/spherical/fixed/free, S(q)-dependent otherwise.
  MatS& C = C_[i];
  const int nP = nP_[i];
  const bool qdep = J.type == JointType::Universal || J.type == JointType::Euler;
  if (basis_dirty_ || (qdep && nP > 0)) {  // C = [T, F columns of the prescribed DOFs]
    const int m = nT_[i] + nP;
    C.resize(6, m);
    C.leftCols(nT_[i]) = Tconst_[i];
    for (int k = 0, col = nT_[i]; k < nvi; ++k)
      if (prescribed_[iv + k]) C.col(col++) = F_[i].col(k);
  } else if (qdep && nvi == 2) {
    C.col(3).head<3>() = Tconst_[i].col(3).head<3>();  // C = T: the universal joint's S(q)-dependent row
  }
  const int m = static_cast<int>(C.cols());
  // Rows C^T (a_i - Xup a_p) = C^T c_i (+ prescribed accelerations); a_p of the world = a0.
  Motion crhs = data_.c[i];
  BodyWork& b = w_->at(i);
  if (p < 0) crhs.tail<3>() += b.g;  // Xup a0 = [0; g_i]
  Vec6& r = b.r;
  if (rotational_[i]) {  // C = [0 Ca; 1 0]
    r.head<3>() = crhs.tail<3>();
    for (int c = 3; c < m; ++c) r[c] = C.col(c).head<3>().dot(crhs.head<3>());
  } else {
    for (int c = 0; c < m; ++c) r[c] = C.col(c).dot(crhs);
  }
  if (nP > 0)
    for (int k = 0, row = nT_[i]; k < nvi; ++k)
      if (prescribed_[iv + k]) r[row++] += presc_acc_[iv + k];
  // Applied forces: -v x* I v + fext, and the actuation F tau on the child, -Xup^T F tau on the parent.
  const Inertia& I = model.inertia[i];
  const Motion& vi = data_.v[i];
  Force fk = -crossForce(vi, I.apply(vi));
  if (fext) fk += (*fext)[i];
  Force& fa = b.fact;
  if (rotational_[i]) {  // F = [Fa; 0]: fa = [Fa tau; 0], Xup^T fa = [E^T Fa tau; 0]
    Vec3 n = Vec3::Zero();
    for (int k = 0; k < nvi; ++k) n += tau[iv + k] * F_[i].col(k).head<3>();
    fa.head<3>() = n;
    fa.tail<3>().setZero();
    fk.head<3>() += n;
    if (p >= 0 && nvi > 0) w_->fknown(p).head<3>().noalias() -= data_.Xup[i].E.transpose() * n;
  } else {
    fa.setZero();
    for (int k = 0; k < nvi; ++k) fa.noalias() += tau[iv + k] * F_[i].col(k);
    fk += fa;
    if (p >= 0 && nvi > 0) w_->fknown(p) -= data_.Xup[i].applyTransposeForce(fa);
  }
  b.fknown = fk;
  if (!leaf_[i]) I.matrix(b.D);  // D_i = M_i, plus the children's updates in factor()
}

void LagrangeDynamics::assembleExtraRows(double t) {
  time_ = t;
  int row = 0;
  for (const auto& c : extra_) {
    evaluateConstraintRows(c, data_.X0, data_.v, t, rows_.data() + row);
    row += c.rows();
  }
  // Rows act on a_g = a + X0 a0: G a = gamma  <=>  G a_g = gamma + G X0 a0.
  for (int j = 0; j < l_; ++j) {
    ConstraintRow& rw = rows_[j];
    if (rw.bodyA >= 0) rw.gamma += rw.gA.tail<3>().dot(w_->g(rw.bodyA));  // X0 a0 = [0; g]
    if (rw.bodyB >= 0) rw.gamma += rw.gB.tail<3>().dot(w_->g(rw.bodyB));
  }
}

void LagrangeDynamics::assembleMaximal(const Model& model, const std::vector<Transform>& X0,
                                       const std::vector<Motion>& vb, const VecX& q,
                                       const std::vector<Motion>& joint_error, const VecX& tau, double t,
                                       const ExternalForces* fext) {
  checkModel(model);
  w_ = &full_;  // factored once, solved twice over the whole scene (maximal.cpp)
  a0_ = gravityOffset(model);
  baumgarte_tree_ = true;
  static const double kZero[6] = {0, 0, 0, 0, 0, 0};
  for (int i = 0; i < N_; ++i) {
    const Joint& J = model.joints[i];
    const int p = parent_[i];
    data_.X0[i] = X0[i];
    data_.v[i] = vb[i];
    w_->g(i) = X0[i].E * a0_.tail<3>();
    // Actual relative transform (drifts off the joint model), relative twist vJ.
    data_.Xup[i] = p < 0 ? X0[i] : X0[i] * X0[p].inverse();
    data_.vJ[i] = p < 0 ? vb[i] : Motion(vb[i] - data_.Xup[i].apply(vb[p]));
    // S(q) and c_J at the fitted q and qd = F^T vJ (F from the previous bases is exact for
    // constant-S joints; universal/Euler recompute F from S(q) first).
    const double* qi = q.data() + model.idx_q[i];
    J.motion(qi, kZero, data_.S[i], data_.c[i]);
    if (J.type == JointType::Universal || J.type == JointType::Euler)
      updateRotationalBases(J, data_.S[i], F_[i], Tconst_[i]);
    double qd[6] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < J.nv; ++k) qd[k] = F_[i].col(k).dot(data_.vJ[i]);
    J.motion(qi, qd, data_.S[i], data_.c[i]);
    data_.c[i] += crossMotion(vb[i], data_.vJ[i]);
    assembleBody(model, i, tau, fext);
    // Errors of the joint rows (T columns only; prescribed rows have no position level).
    const MatS& C = C_[i];
    perr_[i].setZero(C.cols());
    verr_[i].setZero(C.cols());
    perr_[i].head(nT_[i]).noalias() = C.leftCols(nT_[i]).transpose() * joint_error[i];
    verr_[i].head(nT_[i]).noalias() = C.leftCols(nT_[i]).transpose() * data_.vJ[i];
  }
  basis_dirty_ = false;
  assembleExtraRows(t);
  factor(0, N_);
}

}  // namespace anthrodyn
