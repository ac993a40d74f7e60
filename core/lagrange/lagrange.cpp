// LagrangeDynamics: construction, settings, the extra constraints and prescribed DOFs, and
// the forward-dynamics entry (assemble -> factor -> solve -> outputs). The algorithm's parts:
// bases.cpp, assembly.cpp, factor.cpp, tree_solve.cpp (docs/lagrange.md).
#include "core/lagrange/lagrange.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/algorithms/kinematics.hpp"

namespace anthrodyn {

LagrangeDynamics::LagrangeDynamics(const Model& model)
    : N_(model.nbodies()),
      nv_(model.nv),
      data_(model),
      parent_(model.parent),
      nT_(N_, 0),
      nP_(N_, 0),
      dof_body_(model.dof_body),
      perr_(N_),
      verr_(N_),
      leaf_(N_, 1),
      rotational_(N_, 0),
      leaf_pivot_of_(N_, -1),
      prescribed_(model.nv, 0),
      presc_acc_(VecX::Zero(model.nv)),
      qdd_(VecX::Zero(model.nv)),
      fjoint_(N_, Force::Zero()),
      jtau_(VecX::Zero(model.nv)),
      abody_(N_, Motion::Zero()),
      delta_(N_, Motion::Zero()) {
  full_.resize(N_);
  int largest = 0;
  for (std::size_t g = 0; g + 1 < data_.groups.size(); ++g)
    largest = std::max(largest, data_.groups[g + 1] - data_.groups[g]);
  group_.resize(largest);
  w_ = &full_;
  for (int i = 0; i < N_; ++i) {
    const Inertia& I = model.inertia[i];
    Eigen::LLT<Mat6> llt(I.matrix());
    if (!(I.m > 0.0) || llt.info() != Eigen::Success)
      throw std::invalid_argument("body \"" + model.body_names[i] + "\": mass = " + std::to_string(I.m) +
                                  " kg: LagrangeDynamics needs every body to have mass > 0 and a positive-definite "
                                  "inertia (a massless body that cannot be folded into its neighbours, "
                                  "docs/model-format.md): use --algorithm aba or crba");
    const Joint& J = model.joints[i];
    MatS S;
    Vec6 cJ;
    VecX q0(J.nq), qd0 = VecX::Zero(J.nv);
    J.neutral(q0.data());
    J.motion(q0.data(), qd0.data(), S, cJ);
    BodyWork& b = full_.at(i);  // the bases at the neutral configuration (every call rebuilds them)
    jointForceBases(J, S, b.F, b.C);
    nT_[i] = 6 - J.nv;
    perr_[i].setZero(nT_[i]);
    verr_[i].setZero(nT_[i]);
    rotational_[i] = J.type != JointType::Prismatic && J.type != JointType::Free;
    if (parent_[i] >= 0) leaf_[parent_[i]] = 0;
  }
  invertLeafPivots(model);
  resizeExtra();
}

void LagrangeDynamics::Work::resize(int n) {
  base = 0;
  BodyWork zero;
  zero.v.setZero();
  zero.c.setZero();
  zero.D.setZero();
  zero.Dinv.setZero();
  zero.Ninv.setZero();
  zero.Ainv.setZero();
  zero.W.setZero();
  zero.Sl.setZero();
  zero.r.setZero();
  zero.fknown.setZero();
  zero.fact.setZero();
  zero.g.setZero();
  body.assign(n, zero);
  xb.setZero(6 * n);
  xc.setZero(6 * n);
}

void LagrangeDynamics::checkModel(const Model& model) const {
  if (model.nbodies() != N_ || model.nv != nv_)
    throw std::invalid_argument("model: has " + std::to_string(model.nbodies()) + " bodies and nv = " +
                                std::to_string(model.nv) + ", this LagrangeDynamics was sized for " +
                                std::to_string(N_) + " bodies and nv = " + std::to_string(nv_));
}

void LagrangeDynamics::resizeExtra() {
  l_ = 0;
  for (const auto& c : extra_) l_ += c.rows();
  rows_.assign(l_, ConstraintRow());
  Yb_.setZero(6 * N_, l_);
  Yc_.setZero(6 * N_, l_);
  schur_.setIdentity(l_, l_);
  schur_ldlt_.compute(schur_);  // sizes the factorisation's internal storage once
  r_extra_.setZero(l_);
  mu_.setZero(l_);
  lambda_extra_.setZero(l_);
}

int LagrangeDynamics::addConstraint(const ExtraConstraint& c) {
  checkExtraConstraint(c, N_, "constraint");
  extra_.push_back(c);
  extra_id_.push_back(next_id_);
  resizeExtra();
  return next_id_++;
}

int LagrangeDynamics::addLoopPoint(int bodyA, const Vec3& pA, int bodyB, const Vec3& pB, unsigned axes) {
  return addConstraint(ExtraConstraint::point(bodyA, pA, bodyB, pB, axes));
}
int LagrangeDynamics::addLoopWeld(int bodyA, const Vec3& pA, int bodyB, const Vec3& pB, const Mat3& R_AB) {
  return addConstraint(ExtraConstraint::weld(bodyA, pA, bodyB, pB, R_AB));
}
int LagrangeDynamics::addWorldPin(int body, const Vec3& p_body, const Vec3& p_world) {
  return addConstraint(ExtraConstraint::point(body, p_body, -1, p_world));
}
int LagrangeDynamics::addPointTrajectory(int body, const Vec3& p_body, PointTrajectory traj) {
  return addConstraint(ExtraConstraint::pointTrajectory(body, p_body, std::move(traj)));
}
int LagrangeDynamics::addOrientationTrajectory(int body, OrientationTrajectory traj) {
  return addConstraint(ExtraConstraint::orientationTrajectory(body, std::move(traj)));
}

void LagrangeDynamics::removeConstraint(int id) {
  for (size_t k = 0; k < extra_id_.size(); ++k) {
    if (extra_id_[k] != id) continue;
    extra_.erase(extra_.begin() + static_cast<long>(k));
    extra_id_.erase(extra_id_.begin() + static_cast<long>(k));
    resizeExtra();
    return;
  }
  throw std::invalid_argument("constraint id " + std::to_string(id) + ": no such constraint");
}

void LagrangeDynamics::clearConstraints() {
  extra_.clear();
  extra_id_.clear();
  resizeExtra();
}

void LagrangeDynamics::setBaumgarte(const Baumgarte& b) {
  if (!std::isfinite(b.alpha) || !std::isfinite(b.beta) || b.alpha < 0.0 || b.beta < 0.0)
    throw std::invalid_argument("Baumgarte alpha = " + std::to_string(b.alpha) + ", beta = " +
                                std::to_string(b.beta) + ": both must be finite and >= 0");
  baumgarte_ = b;
}

void LagrangeDynamics::prescribeAcceleration(int dof, double qdd_target) {
  if (dof < 0 || dof >= nv_)
    throw std::invalid_argument("dof = " + std::to_string(dof) + ": must be in [0, " + std::to_string(nv_ - 1) + "]");
  if (!std::isfinite(qdd_target))
    throw std::invalid_argument("prescribed acceleration of dof " + std::to_string(dof) + ": must be finite");
  if (!prescribed_[dof]) ++nP_[dof_body_[dof]];
  prescribed_[dof] = 1;
  presc_acc_[dof] = qdd_target;
}

void LagrangeDynamics::releaseDof(int dof) {
  if (dof < 0 || dof >= nv_)
    throw std::invalid_argument("dof = " + std::to_string(dof) + ": must be in [0, " + std::to_string(nv_ - 1) + "]");
  if (prescribed_[dof]) --nP_[dof_body_[dof]];
  prescribed_[dof] = 0;
  presc_acc_[dof] = 0.0;
}

void LagrangeDynamics::releaseAllDofs() {
  for (int k = 0; k < nv_; ++k) prescribed_[k] = 0;
  for (int i = 0; i < N_; ++i) nP_[i] = 0;
  presc_acc_.setZero();
}

bool LagrangeDynamics::isPrescribed(int dof) const { return dof >= 0 && dof < nv_ && prescribed_[dof] != 0; }

const VecX& LagrangeDynamics::forwardDynamics(const Model& model, const VecX& q, const VecX& v, const VecX& tau,
                                              const ExternalForces* fext) {
  return forwardDynamics(model, q, v, tau, 0.0, fext);
}

const VecX& LagrangeDynamics::forwardDynamics(const Model& model, const VecX& q, const VecX& v, const VecX& tau,
                                              double t, const ExternalForces* fext) {
  checkModel(model);
  if (q.size() != model.nq) Model::checkVector(q, model.nq, "q");
  if (v.size() != nv_) Model::checkVector(v, nv_, "v");
  if (tau.size() != nv_) Model::checkVector(tau, nv_, "tau");
  if (fext && static_cast<int>(fext->size()) != N_)
    throw std::invalid_argument("fext: has " + std::to_string(fext->size()) + " entries, expected " +
                                std::to_string(N_));
  a0_ = gravityOffset(model);
  baumgarte_tree_ = false;
  if (l_ == 0) {  // no extra rows: every pass over one group of trees, then the next
    forwardGroups(model, q, v, tau, fext);
    time_ = t;
    return qdd_;
  }
  w_ = &full_;
  // Forward pass: kinematics (RBDA Table 5.1 first loop) and the rows of every joint.
  for (int i = 0; i < N_; ++i) {
    bodyKinematics(model, i, q, v);
    assembleBody(model, i, tau, fext);
  }
  assembleExtraRows(t);
  factor(0, N_);
  solveAccelerations();
  finishOutputs(model, tau, 0, N_);
  return qdd_;
}

// forwardDynamics without extra rows, one group of trees (Data::groups) at a time through
// assembly, factor, solve and outputs, in group_: the same arithmetic as the whole-scene
// order (groups are independent), with the per-body work of a group in a buffer the next
// group overwrites; only the outputs are written per body. Leaves' pivots are constant:
// copied from leaf_pivot_ (the constructor's). A model of one group runs in full_ itself
// (no copies).
void LagrangeDynamics::forwardGroups(const Model& model, const VecX& q, const VecX& v, const VecX& tau,
                                     const ExternalForces* fext) {
  const std::vector<int>& groups = data_.groups;
  const bool one = groups.size() <= 2;
  Work& w = one ? full_ : group_;
  w_ = &w;
  for (std::size_t gi = 0; gi + 1 < groups.size(); ++gi) {
    const int b0 = groups[gi], b1 = groups[gi + 1];
    w.base = b0;
    for (int i = b0; i < b1; ++i) {
      if (leaf_[i] && !one) {
        BodyWork& b = w.at(i);
        const Pivot& c = leaf_pivot_[leaf_pivot_of_[i]];
        b.Dinv = c.Dinv;
        b.Ainv = c.Ainv;
        b.W = c.W;
        b.Sl = c.Sl;
      }
      bodyKinematics(model, i, q, v);
      assembleBody(model, i, tau, fext);
    }
    factor(b0, b1);
    double* xb = w.xb.data();  // body b0 first
    double* xc = w.xc.data();
    const int n = b1 - b0;
    for (int k = 0; k < n; ++k) {  // x_b = applied forces, x_c = the rows' right-hand sides
      Eigen::Map<Vec6>(xb + 6 * k) = w.body[k].fknown;
      Eigen::Map<Vec6>(xc + 6 * k) = w.body[k].r;
    }
    treeSolve(xb, xc, b0, b1);
    for (int k = 0; k < n; ++k) {  // a_i = a_g,i - X0_i a0 (solveAccelerations)
      Motion& a = abody_[b0 + k];
      a = Eigen::Map<const Vec6>(xb + 6 * k);
      a.tail<3>() -= w.body[k].g;
    }
    finishOutputs(model, tau, b0, b1);
  }
}

}  // namespace anthrodyn
