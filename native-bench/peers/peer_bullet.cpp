// Peers/Bullet/*: Bullet 3.24 btMultiBody (Featherstone ABA, double precision) on the URDF
// problem (peer_common.hpp).
//
// libbullet-dev has no URDF importer, so the btMultiBody is built from OUR model read
// from that URDF (readUrdf: the same masses, inertias, axes and placements as every other
// engine loads): base = the pelvis, link i-1 = our body i (parents precede children in
// both), setupRevolute per revolute joint. Bullet's conventions, mapped explicitly:
//   - every link frame L sits at the link's COM with axes along the principal axes of
//     its inertia (Bullet takes a diagonal inertia "in the link frame"): with
//     Ic = P diag(l) P^T in our body frame, L_R_body = P^T (det P = +1);
//   - rotParentToThis is the q = 0 rotation taking parent-L coordinates to this-L
//     coordinates, and Bullet's revolute rotation is btQuaternion(axis, -q) * that:
//     L_R_Lp(q) = P^T R(a, q)^T E_tree P_p = R(P^T a, q)^T (P^T E_tree P_p), so
//     jointAxis = P^T a (in L) and rotParentToThis = P^T E_tree P_p, where E_tree =
//     Xtree.E (joint frame <- parent body) and R(a, q)^T the revolute's Xj rotation;
//   - parentComToThisPivotOffset = P_p^T (Xtree.r - c_p) (parent L frame),
//     thisPivotToThisComOffset = P^T c (our body origin is on the joint);
//   - base velocity: world-frame angular velocity and world-frame velocity OF THE COM;
//     base orientation stored world -> base (m_baseQuat); base accelerations come out
//     in the world frame (angular, then COM linear);
//   - gravity is not applied by the multibody itself (btMultiBodyDynamicsWorld adds it):
//     we add m g at every COM (addLinkForce / addBaseForce, world frame), once;
//   - joint torques via addJointTorque (accumulating: cleared before setting);
//   - linear/angular damping default 0.04 in btMultiBody: set to 0; gyroscopic term on.
// Timed call: computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt = 0, ...) (dt = 0:
// accelerations only, velocities not advanced), after setJointPos of every link
// (Bullet computes its joint rotations in setJointPos, not in the ABA call; ours and the
// other peers compute them from q inside the timed call).
#include <benchmark/benchmark.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <Eigen/Eigenvalues>
#include <stdexcept>

#include "native-bench/peers/peer_common.hpp"

static_assert(sizeof(btScalar) == sizeof(double), "the Bullet peer needs Bullet built in double precision");

namespace anthrodyn::peers {
namespace {

btVector3 bt(const Vec3& v) { return btVector3(v[0], v[1], v[2]); }
btQuaternion btq(const Mat3& R) {
  const Quat q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

/// Principal axes P (columns, det +1) and moments of a body's inertia about its COM.
void principal(const Inertia& I, Mat3& P, Vec3& moments) {
  const Eigen::SelfAdjointEigenSolver<Mat3> es(I.inertiaAboutCom());
  P = es.eigenvectors();
  moments = es.eigenvalues();
  if (P.determinant() < 0) P.col(2) = -P.col(2);
}

class BulletInstance : public Instance {
 public:
  BulletInstance(const Problem& p, bool floating) : ours_(p.model(floating)), floating_(floating) {
    const Model& m = ours_;
    const int n = m.nbodies();
    P_.resize(n);
    c_.resize(n);
    std::vector<Vec3> moments(n);
    for (int i = 0; i < n; ++i) {
      principal(m.inertia[i], P_[i], moments[i]);
      c_[i] = m.inertia[i].com();
    }
    if (m.parent[0] != -1 || !(m.joints[0].type == JointType::Free) != !floating ||
        (!floating && m.joints[0].type != JointType::Fixed))
      throw std::runtime_error("Bullet peer: body 0 must be the (fixed or free) root");
    mb_ = std::make_unique<btMultiBody>(n - 1, m.inertia[0].m, bt(moments[0]), !floating, false);
    for (int i = 1; i < n; ++i) {
      const int par = m.parent[i];
      if (par < 0) throw std::runtime_error("Bullet peer: one tree expected");
      const Transform& X = m.Xtree[i];
      const Mat3 zero = P_[i].transpose() * X.E * P_[par];
      const btVector3 e = bt(P_[par].transpose() * (X.r - c_[par]));
      const btVector3 d = bt(P_[i].transpose() * c_[i]);
      const Joint& j = m.joints[i];
      if (j.type == JointType::Revolute)
        mb_->setupRevolute(i - 1, m.inertia[i].m, bt(moments[i]), par - 1, btq(zero), bt(P_[i].transpose() * j.axes[0]), e, d,
                           true);
      else if (j.type == JointType::Fixed)
        mb_->setupFixed(i - 1, m.inertia[i].m, bt(moments[i]), par - 1, btq(zero), e, d);
      else
        throw std::runtime_error("Bullet peer: joint " + m.joint_names[i] + " is not revolute or fixed");
    }
    mb_->finalizeMultiDof();
    mb_->setLinearDamping(0.0);
    mb_->setAngularDamping(0.0);
    mb_->setUseGyroTerm(true);
    if (mb_->getNumDofs() + (floating ? 6 : 0) != m.nv) throw std::runtime_error("Bullet peer: DOF count mismatch");
    if (!floating) {
      // The welded pelvis frame is the world frame (readUrdf: identity placement).
      mb_->setBasePos(bt(c_[0]));
      mb_->setWorldToBaseRot(btq(P_[0].transpose()));
    }
  }

  void setState(const State& s) override {
    const Model& m = ours_;
    s_ = s;
    mb_->clearForcesAndTorques();
    Mat3 R = Mat3::Identity();  // pelvis axes in world
    if (floating_) {
      const int iq = m.idx_q[0];
      R = Eigen::Map<const Quat>(s.q.data() + iq + 3).normalized().toRotationMatrix();  // (x, y, z, w)
      const Vec3 p = s.q.segment<3>(iq);
      const Vec3 w = s.v.segment<3>(m.idx_v[0]), vb = s.v.segment<3>(m.idx_v[0] + 3);
      mb_->setBasePos(bt(p + R * c_[0]));
      mb_->setWorldToBaseRot(btq((R * P_[0]).transpose()));
      mb_->setBaseOmega(bt(R * w));
      mb_->setBaseVel(bt(R * (vb + w.cross(c_[0]))));  // COM velocity, world frame
      mb_->addBaseForce(bt(m.inertia[0].m * m.gravity));
    }
    for (int i = 1; i < m.nbodies(); ++i) {
      mb_->addLinkForce(i - 1, bt(m.inertia[i].m * m.gravity));
      if (m.joints[i].nv == 0) continue;
      mb_->setJointVel(i - 1, s.v[m.idx_v[i]]);
      mb_->addJointTorque(i - 1, s.tau[m.idx_v[i]]);
    }
    R_ = R;
    loadPositions();
  }
  void loadPositions() {
    for (int i = 1; i < ours_.nbodies(); ++i)
      if (ours_.joints[i].nv == 1) mb_->setJointPos(i - 1, s_.q[ours_.idx_q[i]]);
  }
  void forward() override {
    mb_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, r_, v_, m_, false, false, false);
  }
  void call() override {
    loadPositions();  // Bullet's joint rotations (see the header comment)
    forward();
  }
  VecX accelerations() override {
    const Model& m = ours_;
    const btScalar* out = &r_[mb_->getNumDofs()];  // Bullet's layout: [6 base; joint dofs]
    VecX a = VecX::Zero(m.nv);
    for (int i = 1; i < m.nbodies(); ++i)
      if (m.joints[i].nv == 1) a[m.idx_v[i]] = out[6 + mb_->getLink(i - 1).m_dofOffset];
    if (floating_) {
      const Vec3 w = s_.v.segment<3>(m.idx_v[0]), vb = s_.v.segment<3>(m.idx_v[0] + 3);
      const Vec3 wd = R_.transpose() * Vec3(out[0], out[1], out[2]);  // world -> body
      const Vec3 acom = R_.transpose() * Vec3(out[3], out[4], out[5]);
      // COM acceleration = R (dv_b/dt + w x v_b + dw/dt x c + w x (w x c)), body frame.
      a.segment<3>(m.idx_v[0]) = wd;
      a.segment<3>(m.idx_v[0] + 3) = acom - wd.cross(c_[0]) - w.cross(w.cross(c_[0])) - w.cross(vb);
    }
    return a;
  }

 private:
  const Model& ours_;
  bool floating_;
  std::unique_ptr<btMultiBody> mb_;
  std::vector<Mat3> P_;  ///< principal axes of each body (columns, body frame)
  std::vector<Vec3> c_;  ///< COM of each body (body frame)
  State s_;
  Mat3 R_ = Mat3::Identity();
  btAlignedObjectArray<btScalar> r_;
  btAlignedObjectArray<btVector3> v_;
  btAlignedObjectArray<btMatrix3x3> m_;
};

const RegisterEngine kRegister{Engine{"Bullet", true, [](const Problem& p, bool floating) -> std::unique_ptr<Instance> {
                                         return std::make_unique<BulletInstance>(p, floating);
                                       }}};

void BM_Bullet(benchmark::State& state, bool floating) {
  BulletInstance bullet(problem(), floating);
  const double diff = agreement(bullet, floating, kBenchSeed);
  if (!(diff <= kAgreementTol)) {
    state.SkipWithError(("Bullet disagrees with ours: accel rel diff " + std::to_string(diff)).c_str());
    return;
  }
  for (auto _ : state) {
    bullet.call();
    benchmark::ClobberMemory();
  }
  state.counters["nv"] = problem().model(floating).nv;
  state.counters["accel_rel_diff"] = diff;
}

BENCHMARK_CAPTURE(BM_Bullet, fixed, false)->Name("Peers/Bullet/ABA/fixed");
BENCHMARK_CAPTURE(BM_Bullet, floating, true)->Name("Peers/Bullet/ABA/floating");

}  // namespace
}  // namespace anthrodyn::peers
