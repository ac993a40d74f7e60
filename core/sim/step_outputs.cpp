#include "core/sim/step_outputs.hpp"

#include <algorithm>

#include "core/algorithms/kinematics.hpp"
#include "core/algorithms/rnea.hpp"
#include "core/spatial/array_ops.hpp"

namespace anthrodyn {

StepOutputs::StepOutputs(const Model& full)
    : data_(full),
      q_(full.neutral()),
      v_(VecX::Zero(full.nv)),
      qdd_(VecX::Zero(full.nv)),
      tau_(VecX::Zero(full.nv)),
      f_(full.nbodies(), Force::Zero()),
      fext_(full.nbodies(), Force::Zero()) {}

void StepOutputs::clear(const VecX& q, const VecX& v) {
  q_ = q;
  v_ = v;
  qdd_.setZero();
  tau_.setZero();
  prescribed_ = 0;
  forces_valid_ = false;
}

void StepOutputs::startStep(const VecX& q, const VecX& v) {
  copyDoubles(q.data(), static_cast<int>(q.size()), q_.data());  // (sizes: the full model's, checked by the Simulator)
  copyDoubles(v.data(), static_cast<int>(v.size()), v_.data());
  forces_valid_ = false;
}

void StepOutputs::record(const ReducedModel& r, const VecX& qdd, const VecX& tau, int prescribed) {
  prescribed_ = prescribed;
  if (r.identity) {  // nothing welded: every DOF is a reduced one
    copyDoubles(qdd.data(), r.model.nv, qdd_.data());
    copyDoubles(tau.data(), r.model.nv, tau_.data());
    return;
  }
  qdd_.setZero();  // a welded DOF does not move; its holding torque comes from computeForces
  tau_.setZero();
  for (int k = 0; k < r.model.nv; ++k) {
    qdd_[r.vmap[k]] = qdd[k];
    tau_[r.vmap[k]] = tau[k];
  }
}

const VecX& StepOutputs::jointTorques(const Model& full, const Controls& controls,
                                      const std::vector<PointForce>& ext) {
  computeForces(full, controls, ext);
  return tau_;
}

const std::vector<Force>& StepOutputs::jointForces(const Model& full, const Controls& controls,
                                                   const std::vector<PointForce>& ext) {
  computeForces(full, controls, ext);
  return f_;
}

void StepOutputs::computeForces(const Model& full, const Controls& controls, const std::vector<PointForce>& ext) {
  if (forces_valid_) return;
  if (!ext.empty()) {
    forwardKinematics(full, data_, q_);
    pointForcesOnBodies(ext, data_.X0, fext_);
  }
  rnea(full, data_, q_, v_, qdd_, ext.empty() ? nullptr : &fext_);
  for (int i = 0; i < full.nbodies(); ++i) f_[i] = data_.f[i];
  for (int d = 0; d < full.nv; ++d)
    if (controls.locked(d)) tau_[d] = data_.tau[d];
  forces_valid_ = true;
}

}  // namespace anthrodyn
