#include "core/multibody/data.hpp"

namespace anthrodyn {

Data::Data(const Model& model)
    : Xj(model.nbodies()),
      Xup(model.nbodies()),
      X0(model.nbodies()),
      S(model.nbodies()),
      vJ(model.nbodies(), Motion::Zero()),
      c(model.nbodies(), Motion::Zero()),
      v(model.nbodies(), Motion::Zero()),
      a(model.nbodies(), Motion::Zero()),
      a_g(model.nbodies(), Motion::Zero()),
      f(model.nbodies(), Force::Zero()),
      tau(VecX::Zero(model.nv)),
      Ic(model.nbodies(), Mat6::Zero()),
      bias(VecX::Zero(model.nv)),
      qdd(VecX::Zero(model.nv)) {
  for (int i = 0; i < model.nbodies(); ++i) S[i].setZero(6, model.joints[i].nv);
  groups = treeGroups(model);
  std::size_t largest = 0;
  for (std::size_t g = 0; g + 1 < groups.size(); ++g)
    largest = std::max(largest, static_cast<std::size_t>(groups[g + 1] - groups[g]));
  scratch_stride = static_cast<int>(largest);
  scratch.resize(largest);
  joint_code.resize(model.nbodies());
  for (int i = 0; i < model.nbodies(); ++i) {
    const Joint& J = model.joints[i];
    ArticulatedJointCode& jc = joint_code[i];
    jc.rotational = J.rotationAxes() > 0;
    for (int k = 0; k < J.rotationAxes(); ++k) jc.axis[k] = static_cast<signed char>(signedCoordinateAxisCode(J.axes[k]));
    jc.tree_rotation = model.Xtree[i].E != Mat3::Identity();
    // a segment in its principal axes with its centre of mass on the long axis (the human's but the feet)
    const Inertia& I = model.inertia[i];
    jc.principal = I.Ibar(0, 1) == 0.0 && I.Ibar(0, 2) == 0.0 && I.Ibar(1, 2) == 0.0 && I.Ibar(1, 0) == 0.0 &&
                   I.Ibar(2, 0) == 0.0 && I.Ibar(2, 1) == 0.0 && I.h.x() == 0.0 && I.h.y() == 0.0;
  }
}

void Data::useWorkers(Workers* w) {
  workers = w;
  scratch.resize(static_cast<std::size_t>(scratch_stride) * (w ? w->threads() : 1));
}

}  // namespace anthrodyn
