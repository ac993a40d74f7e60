// See dart_backend.hpp: compiled without anthrodyn's -march flags, like libdart.
#include "dart_backend.hpp"

#include <dart/dynamics/FreeJoint.hpp>
#include <dart/dynamics/Joint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <dart/utils/urdf/DartLoader.hpp>
#include <stdexcept>

namespace anthrodyn::peers::dart_backend {

struct Skeleton::Impl {
  dart::dynamics::SkeletonPtr skel;
  Eigen::VectorXd q, v, tau;  ///< persistent buffers: no allocation per call
};

Skeleton::Skeleton(const std::string& urdf_text, bool floating) : impl_(std::make_unique<Impl>()) {
  using dart::utils::DartLoader;
  DartLoader::Options opt;
  opt.mDefaultRootJointType = floating ? DartLoader::RootJointType::FLOATING : DartLoader::RootJointType::FIXED;
  DartLoader loader(opt);
  impl_->skel = loader.parseSkeletonString(urdf_text, "");
  if (!impl_->skel) throw std::runtime_error("DART: cannot parse the URDF");
  const auto n = static_cast<Eigen::Index>(impl_->skel->getNumDofs());
  impl_->q = Eigen::VectorXd::Zero(n);
  impl_->v = Eigen::VectorXd::Zero(n);
  impl_->tau = Eigen::VectorXd::Zero(n);
}

Skeleton::~Skeleton() = default;

int Skeleton::numDofs() const { return static_cast<int>(impl_->skel->getNumDofs()); }

int Skeleton::dofOfJoint(const std::string& name) const {
  const dart::dynamics::Joint* j = impl_->skel->getJoint(name);
  if (!j || j->getNumDofs() != 1) return -1;
  return static_cast<int>(j->getIndexInSkeleton(0));
}

int Skeleton::freeRootDof() const {
  const auto* j = dynamic_cast<const dart::dynamics::FreeJoint*>(impl_->skel->getRootJoint());
  return j ? static_cast<int>(j->getIndexInSkeleton(0)) : -1;
}

void Skeleton::setGravity(const double g[3]) { impl_->skel->setGravity(Eigen::Vector3d(g[0], g[1], g[2])); }

void Skeleton::freeJointPositions(const double R[9], const double p[3], double out[6]) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R[3 * r + c];
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  const Eigen::Vector6d x = dart::dynamics::FreeJoint::convertToPositions(T);
  for (int k = 0; k < 6; ++k) out[k] = x[k];
}

void Skeleton::setForces(const double* tau) {
  for (Eigen::Index k = 0; k < impl_->tau.size(); ++k) impl_->tau[k] = tau[k];
  impl_->skel->setForces(impl_->tau);
}

void Skeleton::setPositionsVelocities(const double* q, const double* v) {
  for (Eigen::Index k = 0; k < impl_->q.size(); ++k) {
    impl_->q[k] = q[k];
    impl_->v[k] = v[k];
  }
  impl_->skel->setPositions(impl_->q);
  impl_->skel->setVelocities(impl_->v);
}

void Skeleton::computeForwardDynamics() { impl_->skel->computeForwardDynamics(); }

void Skeleton::accelerations(double* out) const {
  const auto n = static_cast<Eigen::Index>(impl_->skel->getNumDofs());
  for (Eigen::Index k = 0; k < n; ++k) out[k] = impl_->skel->getAcceleration(static_cast<std::size_t>(k));
}

}  // namespace anthrodyn::peers::dart_backend
