// What the Simulator reports about a step, on the full model (docs/control.md, "Internal
// forces and outputs"): the first dynamics evaluation's accelerations and generalized
// forces, and -- computed on first access, so a step does not pay for them -- the internal
// forces by RNEA with those accelerations, and the holding torques of locked DOFs.
#pragma once

#include <vector>

#include "core/control/control_laws.hpp"
#include "core/multibody/data.hpp"
#include "core/multibody/forces.hpp"
#include "core/multibody/reduce.hpp"

namespace anthrodyn {

class StepOutputs {
 public:
  explicit StepOutputs(const Model& full);

  /// The outputs of the state (q, v) at rest: no acceleration, no torque (before a first step).
  void clear(const VecX& q, const VecX& v);
  /// The full state at the start of the step being taken; the internal forces become stale.
  void startStep(const VecX& q, const VecX& v);
  /// The first evaluation of the step: accelerations and generalized forces of the reduced
  /// DOFs (r.vmap), the number of prescribed DOFs. Locked DOFs get 0 (see jointTorques).
  void record(const ReducedModel& r, const VecX& qdd, const VecX& tau, int prescribed);
  /// The external forces changed: the internal forces become stale.
  void invalidate() { forces_valid_ = false; }

  /// The full state at the start of the last step (startStep; clear's state before one).
  const VecX& startQ() const { return q_; }
  const VecX& startV() const { return v_; }
  const VecX& acceleration() const { return qdd_; }
  int prescribedDofs() const { return prescribed_; }
  /// nv: the recorded generalized forces, with the holding torque (RNEA) at every DOF locked now.
  const VecX& jointTorques(const Model& full, const Controls& controls, const std::vector<PointForce>& ext);
  /// nbodies: the spatial force each joint transmits parent -> child (body coordinates), RNEA
  /// on the full model at the step's start state with the recorded accelerations and `ext`.
  const std::vector<Force>& jointForces(const Model& full, const Controls& controls,
                                        const std::vector<PointForce>& ext);

  /// Full-model scratch workspace (energies, momentum, poses, lock impulses): its contents
  /// are not the outputs.
  Data& data() { return data_; }

 private:
  void computeForces(const Model& full, const Controls& controls, const std::vector<PointForce>& ext);

  Data data_;
  VecX q_, v_;    ///< start state of the last step
  VecX qdd_, tau_;
  std::vector<Force> f_;
  ExternalForces fext_;
  int prescribed_ = 0;
  bool forces_valid_ = false;
};

}  // namespace anthrodyn
