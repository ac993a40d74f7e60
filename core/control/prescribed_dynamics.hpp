// Forward dynamics with some DOFs' accelerations prescribed (docs/control.md, "Meeting
// acceleration targets"): one callable that owns its workspace, for every forward-dynamics
// Algorithm and AccelerationSolver. The Simulator's solve stage and the motion-capture
// pipeline's Lagrange route go through it.
//
// | solver     | Algorithm | method                                                                    |
// |------------|-----------|---------------------------------------------------------------------------|
// | (m = 0)    | any       | plain ForwardDynamics (algorithms/forward_dynamics.hpp)                     |
// | hybrid     | ABA       | hybridDynamics, RBDA sec. 9.2, O(N) (algorithms/hybrid.hpp)                 |
// | hybrid     | Lagrange  | prescribed DOFs as rows of their joints' blocks, O(N) (lagrange/lagrange.hpp) |
// | hybrid     | CRBA      | dense partition of M: M_FF a_F = tau_F - b_F - M_FP a_P, tau_P = (M a + b)_P |
// | test-force | any       | TestForceSolver over ForwardDynamics, m + 2 calls (control/test_force.hpp)  |
//
// All give the same accelerations and generalized forces (to rounding; tests).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "core/algorithms/forward_dynamics.hpp"
#include "core/algorithms/hybrid.hpp"
#include "core/control/test_force.hpp"

namespace anthrodyn {

/// How prescribed accelerations (controls in acceleration/velocity/angle mode, active limits,
/// kept-locked DOFs) are met.
enum class AccelerationSolver { Hybrid, TestForce };
const char* accelerationSolverName(AccelerationSolver s);             ///< "hybrid", "test-force"
AccelerationSolver accelerationSolverFromName(const std::string& n);  ///< throws std::invalid_argument naming the value

/// What one dynamics evaluation is asked, per DOF: an applied generalized force, and for
/// prescribed DOFs a desired acceleration.
struct DofTargets {
  explicit DofTargets(int nv = 0);
  /// Applied generalized force [N m or N]. At a prescribed DOF it is the applied part only
  /// (a torque control under an active limit): the solved tau minus it is the constraint force.
  VecX tau;
  VecX qdd;                      ///< desired acceleration of prescribed DOFs (ignored elsewhere)
  std::vector<char> prescribed;  ///< != 0: the DOF's acceleration is prescribed
  /// All forces and accelerations zero, nothing prescribed.
  void clear();
  int prescribedCount() const;
};

class PrescribedDynamics {
 public:
  /// Workspace for `model`. max_prescribed sizes the test-force buffers (nv x max_prescribed;
  /// -1 = nv); it is not used by the hybrid solver. Throws std::invalid_argument if the
  /// Algorithm cannot take the model (see ForwardDynamics).
  PrescribedDynamics(const Model& model, Algorithm algorithm, AccelerationSolver solver = AccelerationSolver::Hybrid,
                     int max_prescribed = -1);

  PrescribedDynamics(const PrescribedDynamics&) = delete;  // (qdd() and tau() point into it)
  PrescribedDynamics& operator=(const PrescribedDynamics&) = delete;
  Algorithm algorithm() const { return fd_.algorithm(); }
  AccelerationSolver solver() const { return solver_; }
  /// Switches the solver; for the test-force solver makes room for max_prescribed prescribed
  /// DOFs (-1 = nv; allocates only if more than before).
  void setSolver(AccelerationSolver solver, int max_prescribed = -1);

  /// Accelerations qdd() and generalized forces tau() of every DOF (prescribed DOFs: the
  /// desired acceleration exactly, and the force they need) at the state (q, v), with fext
  /// (nbodies, body coordinates) or nullptr, at time t (Lagrange trajectory constraints).
  /// torques = false: the forces of prescribed DOFs are not asked for (an integrator's inner
  /// stage); the ABA route then leaves tau() NaN at DOFs of wholly prescribed subtrees
  /// (hybridDynamics), the others compute them anyway. Accelerations are the same.
  /// source (or nullptr; only if takesGroupForces()): forces computed inside the solve from its
  /// pass 1 (group_forces.hpp), added to fext's.
  /// Returns the number of prescribed DOFs. No allocation after the first call.
  /// Throws std::runtime_error from the test-force solver (more prescribed DOFs than its
  /// capacity, or a prescribed DOF without inertia).
  int operator()(const Model& model, const VecX& q, const VecX& v, const DofTargets& targets,
                 const ExternalForces* fext = nullptr, double t = 0.0, bool torques = true,
                 GroupForceSource* source = nullptr);
  /// Can a solve take a GroupForceSource? (ABA with the hybrid solver: one hybridDynamics call
  /// per solve, also with nothing prescribed.)
  bool takesGroupForces() const { return solver_ == AccelerationSolver::Hybrid && algorithm() == Algorithm::ABA; }

  const VecX& qdd() const { return *qdd_out_; }
  const VecX& tau() const { return *tau_out_; }
  /// The reduced-coordinate workspace (kinematics of the last call).
  Data& data() { return fd_.data(); }

 private:
  void densePartition(const Model& model, const VecX& q, const VecX& v, const DofTargets& targets,
                      const ExternalForces* fext);

  ForwardDynamics fd_;
  AccelerationSolver solver_;
  HybridWorkspace hybrid_;
  std::unique_ptr<TestForceSolver> test_force_;
  MatX M_;                  ///< CRBA + hybrid: M with the prescribed rows and columns replaced by identity
  Eigen::LLT<MatX> M_llt_;  ///< its factor (both sized on the first CRBA call, like Data::M)
  VecX qdd_, tau_;
  const VecX* qdd_out_ = &qdd_;  ///< the last call's outputs: qdd_, tau_ or the hybrid workspace's
  const VecX* tau_out_ = &tau_;
};

}  // namespace anthrodyn
