#include "core/control/control_laws.hpp"

#include <cmath>
#include <stdexcept>

namespace anthrodyn {

const char* controlModeName(ControlMode m) {
  switch (m) {
    case ControlMode::Free: return "free";
    case ControlMode::Torque: return "torque";
    case ControlMode::Locked: return "locked";
    case ControlMode::Acceleration: return "acceleration";
    case ControlMode::Velocity: return "velocity";
    case ControlMode::Angle: return "angle";
  }
  return "?";
}

ControlMode controlModeFromName(const std::string& n) {
  for (ControlMode m : {ControlMode::Free, ControlMode::Torque, ControlMode::Locked, ControlMode::Acceleration,
                        ControlMode::Velocity, ControlMode::Angle})
    if (n == controlModeName(m)) return m;
  throw std::invalid_argument("control mode \"" + n +
                              "\": must be one of free, torque, locked, acceleration, velocity, angle");
}

Controls::Controls(int nv) : mode(nv, ControlMode::Free), target(VecX::Zero(nv)), trajectory(nv) {}

std::vector<char> Controls::lockedMask() const {
  std::vector<char> m(mode.size(), 0);
  for (std::size_t d = 0; d < mode.size(); ++d) m[d] = mode[d] == ControlMode::Locked;
  return m;
}

int controlAccelerations(const Controls& controls, const ReducedModel& r, const VecX& q, const VecX& v, double t,
                         double T, DofTargets& out) {
  const double kd = 2.0 / T, kp = 1.0 / (T * T), kv = 1.0 / T;  // the laws' gains, divided once
  const int* vmap = r.vmap.data();
  const int* coordinate = r.coordinate.data();
  const ControlMode* mode = controls.mode.data();
  const double* target = controls.target.data();
  double* tau_out = out.tau.data();
  double* qdd_out = out.qdd.data();
  char* prescribed_out = out.prescribed.data();
  for (int k = 0; k < r.model.nv; ++k) {
    const int d = vmap[k];
    double tau = 0.0, qdd = 0.0;  // each output written once
    char prescribed = 1;
    switch (mode[d]) {
      case ControlMode::Free: prescribed = 0; break;
      case ControlMode::Torque:
        prescribed = 0;
        tau = target[d];
        break;
      case ControlMode::Locked: break;  // kept-locked DOF (Lagrange path): a = 0
      case ControlMode::Acceleration: qdd = target[d]; break;
      case ControlMode::Velocity: qdd = (target[d] - v[k]) * kv; break;  // first order: v -> v* with time constant T
      case ControlMode::Angle: {  // critically damped: e'' + 2/T e' + e/T^2 = 0
        double qd = target[d], vd = 0.0, add = 0.0;
        if (const AngleTrajectory& f = controls.trajectory[d]) {
          const double h = kTrajectoryStep;
          const double fm = f(t - h), f0 = f(t), fp = f(t + h);
          if (!std::isfinite(fm) || !std::isfinite(f0) || !std::isfinite(fp)) return k;
          qd = f0;
          vd = (fp - fm) / (2.0 * h);
          add = (fp - 2.0 * f0 + fm) / (h * h);
        }
        qdd = add + kd * (vd - v[k]) + (qd - q[coordinate[k]]) * kp;
        break;
      }
    }
    tau_out[k] = tau;
    qdd_out[k] = qdd;
    prescribed_out[k] = prescribed;
  }
  return -1;
}

bool stateIndependent(const Controls& controls) {
  for (ControlMode m : controls.mode)
    if (m == ControlMode::Velocity || m == ControlMode::Angle) return false;
  return true;
}

int maxPrescribedDofs(const Controls& controls, const ReducedModel& r, bool limits_on) {
  int bound = 0;
  for (int k = 0; k < r.model.nv; ++k) {
    const ControlMode md = controls.mode[r.vmap[k]];
    const bool limited =
        r.coordinate[k] >= 0 && (std::isfinite(r.model.lower[k]) || std::isfinite(r.model.upper[k]));
    bound += (md != ControlMode::Free && md != ControlMode::Torque) || (limits_on && limited);
  }
  return bound;
}

}  // namespace anthrodyn
