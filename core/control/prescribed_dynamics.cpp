#include "core/control/prescribed_dynamics.hpp"

#include <stdexcept>

#include "core/algorithms/crba.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/spatial/array_ops.hpp"

namespace anthrodyn {

const char* accelerationSolverName(AccelerationSolver s) {
  return s == AccelerationSolver::TestForce ? "test-force" : "hybrid";
}

AccelerationSolver accelerationSolverFromName(const std::string& n) {
  if (n == "hybrid") return AccelerationSolver::Hybrid;
  if (n == "test-force") return AccelerationSolver::TestForce;
  throw std::invalid_argument("acceleration solver \"" + n + "\": must be hybrid or test-force");
}

DofTargets::DofTargets(int nv) : tau(VecX::Zero(nv)), qdd(VecX::Zero(nv)), prescribed(nv, 0) {}

void DofTargets::clear() {
  tau.setZero();
  qdd.setZero();
  for (char& p : prescribed) p = 0;
}

int DofTargets::prescribedCount() const {
  int m = 0;
  for (char p : prescribed) m += p != 0;
  return m;
}

PrescribedDynamics::PrescribedDynamics(const Model& model, Algorithm algorithm, AccelerationSolver solver,
                                       int max_prescribed)
    : fd_(model, algorithm),
      solver_(AccelerationSolver::Hybrid),
      hybrid_(model),
      qdd_(VecX::Zero(model.nv)),
      tau_(VecX::Zero(model.nv)) {
  setSolver(solver, max_prescribed);
}

void PrescribedDynamics::setSolver(AccelerationSolver solver, int max_prescribed) {
  solver_ = solver;
  if (solver != AccelerationSolver::TestForce) return;
  const int nv = static_cast<int>(qdd_.size());
  const int cap = max_prescribed < 0 ? nv : max_prescribed;
  if (!test_force_ || test_force_->capacity() < cap) test_force_ = std::make_unique<TestForceSolver>(nv, cap);
}

int PrescribedDynamics::operator()(const Model& model, const VecX& q, const VecX& v, const DofTargets& targets,
                                   const ExternalForces* fext, double t, bool torques, GroupForceSource* source) {
  if (source && !takesGroupForces())
    throw std::invalid_argument("PrescribedDynamics: a GroupForceSource needs the ABA algorithm and the hybrid solver");
  const int m = targets.prescribedCount();
  LagrangeDynamics* lag = fd_.lagrange();
  qdd_out_ = &qdd_;
  tau_out_ = &tau_;
  if (m == 0 && !source) {
    if (lag) lag->releaseAllDofs();
    qdd_out_ = &fd_(model, q, v, targets.tau, fext, t);  // (its own output, read where it is)
    copyDoubles(targets.tau.data(), model.nv, tau_.data());
  } else if (solver_ == AccelerationSolver::Hybrid) {
    switch (fd_.algorithm()) {
      case Algorithm::ABA:
        // (its outputs as they are: a prescribed DOF's qdd is the target exactly, no copies)
        hybridDynamics(model, fd_.data(), hybrid_, q, v, targets.tau, targets.qdd, targets.prescribed, fext,
                       torques, source);
        qdd_out_ = &hybrid_.qdd;
        tau_out_ = &hybrid_.tau;
        return m;
      case Algorithm::Lagrange:  // prescribed DOFs as extra rows of their joints' blocks
        lag->releaseAllDofs();
        for (int k = 0; k < model.nv; ++k)
          if (targets.prescribed[k]) lag->prescribeAcceleration(k, targets.qdd[k]);
        qdd_ = fd_(model, q, v, targets.tau, fext, t);
        tau_ = lag->jointTorques();
        break;
      case Algorithm::CRBA: densePartition(model, q, v, targets, fext); break;
    }
  } else {
    if (lag) lag->releaseAllDofs();
    auto fd = [&](const VecX& tau, VecX& out) { out = fd_(model, q, v, tau, fext, t); };
    test_force_->solve(fd, targets.tau, targets.qdd, targets.prescribed);
    qdd_ = test_force_->qdd();
    tau_ = test_force_->tau();
  }
  if (m > 0)
    for (int k = 0; k < model.nv; ++k)
      if (targets.prescribed[k]) qdd_[k] = targets.qdd[k];  // exact by construction (no rounding drift of locked DOFs)
  return m;
}

// M a + b = tau split into force DOFs F and prescribed DOFs P (b = C v + g - J^T fext):
//   M_FF a_F = tau_F - b_F - M_FP a_P,   tau_P = (M a + b)_P.
// Solved at full size: the P rows and columns of M are replaced by the identity and the P
// entries of the right-hand side by a_P, so the matrix is block-diagonal [M_FF, 1] (positive
// definite) and its size never changes: the factor's storage is reused, no allocation.
void PrescribedDynamics::densePartition(const Model& model, const VecX& q, const VecX& v, const DofTargets& targets,
                                        const ExternalForces* fext) {
  Data& data = fd_.data();
  const VecX& b = biasForces(model, data, q, v, fext);
  const MatX& M = crba(model, data, q);
  qdd_ = targets.tau - b;  // the right-hand side, solved in place
  for (int p = 0; p < model.nv; ++p)
    if (targets.prescribed[p]) qdd_.noalias() -= M.col(p) * targets.qdd[p];
  M_ = M;
  for (int p = 0; p < model.nv; ++p)
    if (targets.prescribed[p]) {
      M_.row(p).setZero();
      M_.col(p).setZero();
      M_(p, p) = 1.0;
      qdd_[p] = targets.qdd[p];
    }
  M_llt_.compute(M_);
  M_llt_.solveInPlace(qdd_);
  tau_.noalias() = M * qdd_;
  tau_ += b;
  for (int k = 0; k < model.nv; ++k)
    if (!targets.prescribed[k]) tau_[k] = targets.tau[k];
}

}  // namespace anthrodyn
