// Peers/DART/*: DART 6.12 on the URDF problem (peer_common.hpp).
//
// The DART calls live in dart_backend.cpp (compiled with DART's flags, see dart_backend.hpp).
// Loading: dart::utils::DartLoader::parseSkeletonString on the same URDF text; the root
// joint DART adds to the root link is a WeldJoint (RootJointType::FIXED) or a FreeJoint
// (RootJointType::FLOATING). URDF limits are only enforced by DART's constraint solver
// (World::step), not by Skeleton::computeForwardDynamics, and the file has no <dynamics>
// (no damping / friction), so the call is plain forward dynamics. Gravity (0, 0, -9.81).
//
// DOFs mapped by joint NAME (URDF joint name = our DOF name; one DOF per revolute).
// FreeJoint conventions (DART 6):
//   positions  = [log(R) (rotation vector, body->world); p (world)]  ours: [p; quat (x,y,z,w)]
//   velocities = [w; v] of the body in the BODY frame: the same twist as ours
//   accelerations = d/dt of those body-frame components: the same as ours
// (checked: agreement to ~1e-12 in peer_agreement on several states).
// DART computes kinematics lazily and caches them; the timed call therefore sets positions
// and velocities first (invalidating the caches) so the work includes kinematics, as ours.
#include <benchmark/benchmark.h>

#include <stdexcept>

#include "native-bench/peers/dart_backend.hpp"
#include "native-bench/peers/peer_common.hpp"

namespace anthrodyn::peers {
namespace {

class DartInstance : public Instance {
 public:
  DartInstance(const Problem& p, bool floating) : ours_(p.model(floating)), floating_(floating), skel_(p.urdf_text, floating) {
    const double g[3] = {ours_.gravity[0], ours_.gravity[1], ours_.gravity[2]};
    skel_.setGravity(g);
    const int n = skel_.numDofs();
    if (n != ours_.nv) throw std::runtime_error("DART: " + std::to_string(n) + " DOFs, ours " + std::to_string(ours_.nv));
    map_.assign(ours_.nv, -1);
    for (int i = 0; i < ours_.nbodies(); ++i) {
      const Joint& j = ours_.joints[i];
      if (j.type == JointType::Free) {
        root_ = skel_.freeRootDof();
        if (root_ < 0) throw std::runtime_error("DART: root joint is not a FreeJoint");
        root_q_ = ours_.idx_q[i];
        root_v_ = ours_.idx_v[i];
      } else if (j.nv == 1) {
        const std::string& name = ours_.dof_names[ours_.idx_v[i]];
        map_[ours_.idx_v[i]] = skel_.dofOfJoint(name);
        if (map_[ours_.idx_v[i]] < 0) throw std::runtime_error("DART: no 1-DOF joint named " + name);
      } else if (j.nv != 0) {
        throw std::runtime_error("DART peer: joint " + ours_.joint_names[i] + " not 1-DOF");
      }
    }
    q_.resize(n);
    v_.resize(n);
    tau_.resize(n);
    a_.resize(n);
  }

  void setState(const State& s) override {
    for (int k = 0; k < ours_.nv; ++k) {
      if (map_[k] < 0) continue;
      q_[map_[k]] = s.q[ours_.idx_q[ours_.dof_body[k]]];  // 1-DOF joint: its only coordinate
      v_[map_[k]] = s.v[k];
      tau_[map_[k]] = s.tau[k];
    }
    if (floating_) {
      const double* q = s.q.data() + root_q_;
      const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R =
          Eigen::Map<const Quat>(q + 3).normalized().toRotationMatrix();  // (x, y, z, w) = Eigen's order
      skel_.freeJointPositions(R.data(), q, &q_[root_]);
      for (int k = 0; k < 6; ++k) {
        v_[root_ + k] = s.v[root_v_ + k];  // [w; v], body frame, as ours
        tau_[root_ + k] = 0.0;             // unactuated root (randomState)
      }
    }
    skel_.setForces(tau_.data());
    loadState();
  }
  void loadState() { skel_.setPositionsVelocities(q_.data(), v_.data()); }
  void forward() override { skel_.computeForwardDynamics(); }
  void call() override {
    loadState();  // invalidate DART's cached kinematics (see the header comment)
    forward();
  }
  VecX accelerations() override {
    skel_.accelerations(a_.data());
    VecX a = VecX::Zero(ours_.nv);
    for (int k = 0; k < ours_.nv; ++k)
      if (map_[k] >= 0) a[k] = a_[map_[k]];
    if (floating_)
      for (int k = 0; k < 6; ++k) a[root_v_ + k] = a_[root_ + k];
    return a;
  }

 private:
  const Model& ours_;
  bool floating_;
  dart_backend::Skeleton skel_;
  std::vector<int> map_;  ///< our DOF -> DART DOF index (1-DOF joints)
  int root_ = -1, root_q_ = -1, root_v_ = -1;
  std::vector<double> q_, v_, tau_, a_;  ///< in DART's DOF order
};

const RegisterEngine kRegister{Engine{"DART", true, [](const Problem& p, bool floating) -> std::unique_ptr<Instance> {
                                         return std::make_unique<DartInstance>(p, floating);
                                       }}};

void BM_Dart(benchmark::State& state, bool floating) {
  DartInstance dart(problem(), floating);
  const double diff = agreement(dart, floating, kBenchSeed);
  if (!(diff <= kAgreementTol)) {
    state.SkipWithError(("DART disagrees with ours: accel rel diff " + std::to_string(diff)).c_str());
    return;
  }
  for (auto _ : state) {
    dart.call();
    benchmark::ClobberMemory();
  }
  state.counters["nv"] = problem().model(floating).nv;
  state.counters["accel_rel_diff"] = diff;
}

BENCHMARK_CAPTURE(BM_Dart, fixed, false)->Name("Peers/DART/computeForwardDynamics/fixed");
BENCHMARK_CAPTURE(BM_Dart, floating, true)->Name("Peers/DART/computeForwardDynamics/floating");

}  // namespace
}  // namespace anthrodyn::peers
