// Simulator: state, per-DOF controls, locking, limits, external forces and a fixed-step
// integrator over any forward-dynamics method. This is what the CLI scenarios and the
// WebAssembly module drive. It orchestrates; the stages are their own functions and types
// (docs/control.md): reduceModel (multibody/reduce.hpp), controlAccelerations
// (control/control_laws.hpp), LimitActiveSet (control/limits.hpp), PrescribedDynamics
// (control/prescribed_dynamics.hpp), lockImpulse (control/lock_impulse.hpp), StepOutputs
// (sim/step_outputs.hpp).
//
// CONTRACT (shared by core/sim/simulator.cpp, wasm/ and the CLI): keep these signatures
// stable; add to them rather than change them.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/algorithms/forward_dynamics.hpp"
#include "core/algorithms/integrators.hpp"
#include "core/contact/contact_settings.hpp"
#include "core/contact/contact_stage.hpp"
#include "core/contact/ground.hpp"
#include "core/contact/pgs.hpp"
#include "core/contact/shapes.hpp"
#include "core/control/control_laws.hpp"
#include "core/control/prescribed_dynamics.hpp"
#include "core/multibody/forces.hpp"
#include "core/multibody/model.hpp"

namespace anthrodyn {

// AccelerationSolver (+ accelerationSolverName/FromName) is in core/control/prescribed_dynamics.hpp,
// ControlMode (+ controlModeName/FromName) in core/control/control_laws.hpp; both come with
// this header.

/// What a viewer shows of the current state besides the poses (Simulator::summary).
struct StateSummary {
  double kinetic = 0.0, potential = 0.0;   ///< [J] (potential zero at the world origin)
  Force momentum = Force::Zero();          ///< [angular about the world origin; linear], world
  Vec3 angular_momentum_com = Vec3::Zero();  ///< about the centre of mass, world
  Vec3 com = Vec3::Zero();                 ///< centre of mass, world
};

class Simulator {
 public:
  /// Takes the full model; initial state = neutral configuration, zero velocity.
  explicit Simulator(Model model);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const Model& model() const;  ///< the full model (all DOFs, locked or not)

  // ---- state (full-model coordinates: size model().nq / nv) ---------------------
  const VecX& q() const;
  const VecX& v() const;
  double time() const;
  /// Checked: sizes, finiteness, unit quaternions. Resets time to 0 and makes this the reset state.
  void setState(const VecX& q, const VecX& v);
  /// Back to the state given by the last setState (or neutral), time 0; controls kept.
  void reset();

  // ---- settings -------------------------------------------------------------------
  /// Forward-dynamics method of every evaluation: ABA (default), CRBA (dense, O(N^3); with
  /// prescribed DOFs an exact partition of M) or Lagrange (control/prescribed_dynamics.hpp).
  /// Rebuilds the reduced model now; throws std::invalid_argument, settings unchanged, if the
  /// method cannot take it (Lagrange: a massless body).
  void setAlgorithm(Algorithm a);
  Algorithm algorithm() const;
  void setIntegrator(IntegratorType t);
  IntegratorType integrator() const;
  void setTimeStep(double dt);  ///< (0, 0.1] s, else std::invalid_argument
  double timeStep() const;
  /// Threads a step may use (core/parallel/workers.hpp): the O(N) dynamics and the ground
  /// cull split the scene's humans over them; the results are the same bit for bit. In [1, 64];
  /// more than 1 needs a build with threads (Workers::available()), else std::invalid_argument.
  /// Starts or stops threads (allocates; never inside a step). Default 1.
  void setThreads(int threads);
  int threads() const;
  void setAccelerationSolver(AccelerationSolver s);
  AccelerationSolver accelerationSolver() const;
  void setGravity(const Vec3& g);
  /// Enforce the model's range-of-motion limits (default on).
  void setLimitsEnabled(bool on);
  bool limitsEnabled() const;
  /// Time constant T [s] of the laws that turn Velocity and Angle targets into desired
  /// accelerations (docs/control.md): Velocity: qdd = (v* - v)/T; Angle: critically damped
  /// qdd = qdd* + 2/T (v* - v) + 1/T^2 (q* - q). Default 0.05 s; the law uses max(T, 2 dt).
  /// Must be in (0, 10], else std::invalid_argument.
  void setTrackingTimeConstant(double T);
  double trackingTimeConstant() const;
  /// Time constant of the limit law (docs/control.md): 2 timeStep().
  double limitTimeConstant() const;

  // ---- control per DOF (index into model().dof_names) -----------------------------
  /// Throws std::invalid_argument for an out-of-range DOF, a non-finite target, or a
  /// mode the DOF cannot take (Angle and Locked need a DOF with a scalar coordinate,
  /// i.e. not a spherical/free joint).
  void setControl(int dof, ControlMode mode, double target = 0.0);
  /// Desired angle as a function of time (mode becomes Angle).
  void setAngleTrajectory(int dof, std::function<double(double)> angle_of_t);
  ControlMode controlMode(int dof) const;
  double controlTarget(int dof) const;
  int dofIndex(const std::string& name) const;  ///< throws std::invalid_argument if unknown

  // ---- external forces ----------------------------------------------------------
  /// A force (world coordinates, N) applied at a point given in body coordinates; stays
  /// until cleared. body out of range -> std::invalid_argument.
  void setExternalForce(int body, const Vec3& point_body, const Vec3& force_world);
  void clearExternalForces();

  // ---- contact (docs/contact.md) --------------------------------------------------
  /// The ground half-space (checkedGround: throws std::invalid_argument naming the field;
  /// settings unchanged). A Simulator starts with the ground off (Ground::enabled = false).
  void setGround(const Ground& g);
  const Ground& ground() const;  ///< with a unit normal
  /// Contact model and parameters (checkContactSettings). Turning self or body collision on
  /// builds the pair filter (allocates) before the next step.
  void setContactSettings(const ContactSettings& s);
  const ContactSettings& contactSettings() const;
  /// Collision shapes on full-model bodies (checkContactShapes). The default is
  /// visualContactShapes(model()); the human scenarios and Scene set humanContactShapes.
  void setContactShapes(const ContactShapes& shapes);
  const ContactShapes& contactShapes() const;
  /// The contacts of the first dynamics evaluation of the last step: entries [0, contactCount()).
  const std::vector<Contact>& contacts() const;
  int contactCount() const;
  /// Per foot of contactShapes().feet (in that order): total ground force and centre of
  /// pressure, from the same contacts.
  const std::vector<FootLoad>& footLoads() const;
  /// The most contacts one evaluation can hold (ground shapes + ContactStage::kPairsPerShape
  /// per segment shape); overlapping pairs beyond it get no force and are counted here:
  int maxContacts() const;
  long contactOverflow() const;
  /// The rigid model (ContactModel::Rigid with the ground or segment contact on) steps by
  /// velocity-level time stepping, a semi-implicit Euler step of its own whatever integrator()
  /// says (docs/contact.md "Rigid model"). Its last step's projected Gauss-Seidel: sweeps and
  /// residual of the contact solve, and of the drift projection (zero sweeps: none needed).
  /// Unchanged by steps of the compliant model.
  const PgsStats& rigidSolverStats() const;
  const PgsStats& rigidProjectionStats() const;

  // ---- stepping -----------------------------------------------------------------------
  /// n fixed steps of timeStep(). Throws std::runtime_error naming the stage and the
  /// first offending DOF if the state becomes non-finite; the last good state is kept.
  void step(int n = 1);

  // ---- outputs (valid after a step; full-model sizes) --------------------------------
  // acceleration / jointTorques / jointForces describe the first dynamics evaluation of
  // the last step (the state at the start of that step); see docs/control.md.
  const VecX& acceleration() const;         ///< nv: joint accelerations of the last step
  const VecX& jointTorques() const;         ///< nv: generalized forces applied (controls, limits, required torques)
  const std::vector<Force>& jointForces() const;  ///< nbodies: spatial force each joint transmits parent->child, body coords
  double kineticEnergy() const;
  double potentialEnergy() const;
  Force momentumWorld() const;   ///< [angular about world origin; linear], world frame
  Vec3 angularMomentumCom() const;
  Vec3 centerOfMass() const;
  /// World pose of every body: 7 doubles per body [px, py, pz, qx, qy, qz, qw].
  void bodyPoses(double* out) const;
  /// kineticEnergy() ... centerOfMass() and, if poses is not null, bodyPoses(poses): the same
  /// numbers from ONE kinematics pass (each getter above runs its own). Allocates nothing.
  void summary(StateSummary& out, double* poses = nullptr) const;
  /// Number of DOFs currently in the reduced (unlocked) state.
  int activeDofs() const;
  /// Number of DOFs whose acceleration was prescribed (controls and active limits) in the
  /// first evaluation of the last step.
  int prescribedDofs() const;
  /// Forward-dynamics solves in the last step: one per integrator stage (1 for Euler, 4 for
  /// RK4), plus one re-solve for every change of a stage's limit active set (a limit
  /// released or held again, docs/control.md). Test-force counts as one solve (its m + 1
  /// dynamics calls inside). A rigid-model step (rigidSolverStats) counts its own: 2 with the
  /// articulated Delassus route, 3 n_c + 2 with test impulses, +1 with a drift projection.
  int dynamicsSolves() const;
  /// Bodies of the reduced model the step integrates (locked joints folded away).
  int activeBodies() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anthrodyn
