// Per-DOF control modes and the laws that turn them into what one dynamics evaluation is
// asked (docs/control.md, "Control modes"): an applied torque, or a prescribed acceleration.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/control/prescribed_dynamics.hpp"
#include "core/multibody/reduce.hpp"

namespace anthrodyn {

/// Per-DOF control mode.
///  Free:         zero joint torque.
///  Torque:       target = applied torque [N m or N].
///  Locked:       the DOF is welded at its current value; it leaves the state.
///  Acceleration: target = desired acceleration [rad/s^2].
///  Velocity:     target = desired velocity; converted to an acceleration by controlAccelerations.
///  Angle:        target = desired angle (or a function of time); converted likewise.
enum class ControlMode { Free, Torque, Locked, Acceleration, Velocity, Angle };
const char* controlModeName(ControlMode m);             ///< "free", "torque", "locked", "acceleration", "velocity", "angle"
ControlMode controlModeFromName(const std::string& n);  ///< throws std::invalid_argument

/// Desired angle [rad or m] as a function of time [s].
using AngleTrajectory = std::function<double(double)>;

/// Step [s] of the central differences that give an angle trajectory's velocity and
/// acceleration feed-forward.
constexpr double kTrajectoryStep = 1e-4;

/// The controls of every DOF of a model (full-model DOF indices).
struct Controls {
  explicit Controls(int nv = 0);
  std::vector<ControlMode> mode;            ///< nv
  VecX target;                              ///< nv: torque, acceleration, velocity or angle (see ControlMode)
  std::vector<AngleTrajectory> trajectory;  ///< nv: set for Angle DOFs that follow a trajectory
  bool locked(int dof) const { return mode[dof] == ControlMode::Locked; }
  /// nv flags: 1 for every Locked DOF (the argument of reduceModel).
  std::vector<char> lockedMask() const;
};

/// What the controls ask of the reduced DOFs at the state (q, v) (reduced model r) at time t,
/// with tracking time constant T [s]:
///   Free: nothing;  Torque: tau = target;  Locked (kept in the state): qdd = 0;
///   Acceleration: qdd = target;  Velocity: qdd = (v* - v) / T;
///   Angle: qdd = qdd*(t) + 2/T (v*(t) - v) + (q*(t) - q) / T^2 (critically damped), with
///   v*, qdd* central differences (step kTrajectoryStep) of a trajectory, or 0 for a constant target.
/// Overwrites every entry of out (size r.model.nv). Returns -1, or the first reduced DOF whose
/// trajectory gave a non-finite value (out is then incomplete). No allocation.
int controlAccelerations(const Controls& controls, const ReducedModel& r, const VecX& q, const VecX& v, double t,
                         double T, DofTargets& out);

/// Do controlAccelerations' outputs depend on neither the state nor the time? True when every
/// mode is Free, Torque, Locked or Acceleration (Velocity and Angle track the state): then one
/// evaluation's targets hold for every later one until the controls change.
bool stateIndependent(const Controls& controls);

/// Upper bound on the reduced DOFs one evaluation can prescribe: prescribed modes,
/// kept-locked DOFs and, with limits on, DOFs with a finite range-of-motion bound (they may
/// engage). Sizes the test-force solver.
int maxPrescribedDofs(const Controls& controls, const ReducedModel& r, bool limits_on);

}  // namespace anthrodyn
