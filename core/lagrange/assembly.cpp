// Assembly of the Lagrange system at a state: each joint's rows C^T (a_i - Xup a_p) = r_i,
// the applied forces, and the extra constraint rows -- from reduced coordinates
// (forwardDynamics) or from body states (assembleMaximal, the maximal-coordinate path).
#include "core/lagrange/lagrange.hpp"

#include "core/algorithms/kinematics.hpp"

namespace anthrodyn {

// Kinematics of body i at (q, v) (RBDA Table 5.1, first loop) into its Work entry: Xup,
// v_i = Xup v_p + vJ, c_i = c_J + v_i x vJ, the gravity offset g_i and the bases F, C at S(q)
// (S itself is not kept); X0 and v also into data_ when extra rows need them. Parent first.
void LagrangeDynamics::bodyKinematics(const Model& model, int i, const VecX& q, const VecX& v) {
  const Joint& J = model.joints[i];
  const int p = parent_[i];
  const double* qi = q.data() + model.idx_q[i];
  const double* qdi = v.data() + model.idx_v[i];
  BodyWork& b = w_->at(i);
  const BodyWork* P = p >= 0 ? &w_->at(p) : nullptr;
  Transform& Xup = b.Xup;
  Motion& vi = b.v;
  Motion& ci = b.c;
  Vec3& gi = b.g;
  MatS Tp;  // T, when prescribed columns follow it in C
  MatS& T = nP_[i] > 0 ? Tp : b.C;
  const Transform& Xt = model.Xtree[i];
  const int n = J.rotationAxes();
  if (n > 0) {
    // Revolute, universal, Euler: Xup = (E, r_tree) and S's columns [sc_k; 0] from the rotation
    // chain, vJ = [w; 0], c_J = [cJ; 0] -- the routines jointKinematics uses (kinematics.hpp).
    Mat3 E;
    Vec3 sc[3];
    detail::rotationalJointAxes(J, Xt, data_.joint_code[i], qi, E, sc);
    Xup.E = E;
    Xup.r = Xt.r;
    rotationalForceBases(n, sc, b.F, T);
    Vec3 w, cJ;
    detail::rotationalJointMotion(n, sc, qdi, w, cJ);
    if (!P) {  // v = vJ, c = c_J (vJ x vJ = 0)
      vi.head<3>() = w;
      vi.tail<3>().setZero();
      ci.head<3>() = cJ;
      ci.tail<3>().setZero();
      gi = E * a0_.tail<3>();
    } else {
      const Vec3 wp = P->v.head<3>();
      const Vec3 wi = E * wp + w;
      const Vec3 ui = E * (P->v.tail<3>() - Xt.r.cross(wp));
      vi.head<3>() = wi;
      vi.tail<3>() = ui;
      ci.head<3>() = cJ + wi.cross(w);  // c_J + v x vJ
      ci.tail<3>() = ui.cross(w);
      gi = E * P->g;
    }
  } else {
    // Joint::calc as jointKinematics does it, into locals (Xj, S and vJ are not kept).
    Transform Xj;
    MatS S;
    Motion vJ;
    J.calc(qi, qdi, Xj, S, ci, vJ);  // c_J into c
    if (Xt.E == Mat3::Identity()) {  // Xup = Xj Xtree
      Xup.E = Xj.E;
      Xup.r = Xt.r + Xj.r;
    } else {
      Xup = Xj * Xt;
    }
    jointForceBases(J, S, b.F, T);
    if (!P) {
      vi = vJ;
      gi = Xup.E * a0_.tail<3>();
    } else {
      vi = Xup.apply(P->v) + vJ;
      gi = Xup.E * P->g;
    }
    ci += crossMotion(vi, vJ);
  }
  if (nP_[i] > 0) constraintBasis(model, i, T, b);
  if (l_ > 0) {
    data_.X0[i] = p < 0 ? Xup : Xup * data_.X0[p];
    data_.v[i] = vi;
  }
}

// C = [T, the columns of F of the joint's prescribed DOFs] (their rows "qdd_k = target").
void LagrangeDynamics::constraintBasis(const Model& model, int i, const MatS& T, BodyWork& b) const {
  const int nvi = model.joints[i].nv, iv = model.idx_v[i];
  MatS& C = b.C;
  C.resize(6, nT_[i] + nP_[i]);
  C.leftCols(nT_[i]) = T;
  for (int k = 0, col = nT_[i]; k < nvi; ++k)
    if (prescribed_[iv + k]) C.col(col++) = b.F.col(k);
}

// Needs the body's Work entry from bodyKinematics: Xup, c (= c_J + v x vJ), v, g and the
// bases F, C at S(q).
void LagrangeDynamics::assembleBody(const Model& model, int i, const VecX& tau, const ExternalForces* fext) {
  const Joint& J = model.joints[i];
  const int p = parent_[i];
  const int nvi = J.nv, iv = model.idx_v[i];
  BodyWork& b = w_->at(i);
  const MatS& C = b.C;
  const MatS& F = b.F;
  const int nP = nP_[i];
  const int m = static_cast<int>(C.cols());
  // Rows C^T (a_i - Xup a_p) = C^T c_i (+ prescribed accelerations); a_p of the world = a0.
  Motion crhs = b.c;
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
  const Motion& vi = b.v;
  Force fk = -crossForce(vi, I.apply(vi));
  if (fext) fk += (*fext)[i];
  Force& fa = b.fact;
  if (rotational_[i]) {  // F = [Fa; 0]: fa = [Fa tau; 0], Xup^T fa = [E^T Fa tau; 0]
    Vec3 n = Vec3::Zero();
    for (int k = 0; k < nvi; ++k) n += tau[iv + k] * F.col(k).head<3>();
    fa.head<3>() = n;
    fa.tail<3>().setZero();
    fk.head<3>() += n;
    if (p >= 0 && nvi > 0) w_->at(p).fknown.head<3>().noalias() -= b.Xup.E.transpose() * n;
  } else {
    fa.setZero();
    for (int k = 0; k < nvi; ++k) fa.noalias() += tau[iv + k] * F.col(k);
    fk += fa;
    if (p >= 0 && nvi > 0) w_->at(p).fknown -= b.Xup.applyTransposeForce(fa);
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
    if (rw.bodyA >= 0) rw.gamma += rw.gA.tail<3>().dot(w_->at(rw.bodyA).g);  // X0 a0 = [0; g]
    if (rw.bodyB >= 0) rw.gamma += rw.gB.tail<3>().dot(w_->at(rw.bodyB).g);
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
    BodyWork& b = full_.at(i);
    data_.X0[i] = X0[i];
    data_.v[i] = vb[i];
    b.v = vb[i];
    b.g = X0[i].E * a0_.tail<3>();
    // Actual relative transform (drifts off the joint model), relative twist vJ.
    b.Xup = p < 0 ? X0[i] : X0[i] * X0[p].inverse();
    const Motion vJ = p < 0 ? vb[i] : Motion(vb[i] - b.Xup.apply(vb[p]));
    // S(q) and its bases at the fitted q, then c_J at qd = F^T vJ.
    const double* qi = q.data() + model.idx_q[i];
    MatS S, Tp;
    MatS& T = nP_[i] > 0 ? Tp : b.C;
    Vec6 cJ;
    J.motion(qi, kZero, S, cJ);
    jointForceBases(J, S, b.F, T);
    if (nP_[i] > 0) constraintBasis(model, i, T, b);
    double qd[6] = {0, 0, 0, 0, 0, 0};
    for (int k = 0; k < J.nv; ++k) qd[k] = b.F.col(k).dot(vJ);
    J.motion(qi, qd, S, cJ);
    b.c = cJ + crossMotion(vb[i], vJ);
    assembleBody(model, i, tau, fext);
    // Errors of the joint rows (T columns only; prescribed rows have no position level).
    const MatS& C = b.C;
    perr_[i].setZero(C.cols());
    verr_[i].setZero(C.cols());
    perr_[i].head(nT_[i]).noalias() = C.leftCols(nT_[i]).transpose() * joint_error[i];
    verr_[i].head(nT_[i]).noalias() = C.leftCols(nT_[i]).transpose() * vJ;
  }
  assembleExtraRows(t);
  factor(0, N_);
}

}  // namespace anthrodyn
