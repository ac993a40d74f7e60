// External forces computed inside a hybrid-dynamics solve from its own pass 1 (docs/contact.md,
// "Contacts inside the solve"). Forces that depend on the state -- the compliant ground
// contacts -- need the world pose and velocity of every body they touch, and pass 1 has just
// computed both, in each tree's aligned frame (aba_steps.hpp). A GroupForceSource is called once
// per group of trees (Data::groups), between pass 1 and pass 2, and adds its forces to the bias
// forces pA through GroupPoses: the separate world kinematics of the contact stage
// (world_kinematics.hpp, ground_cull.hpp) is not needed on this route.
//
// For body i with tree root t (R_t, p_t its world pose) and aligned frame (R_i: its axes in the
// root's, o_i: its origin from the root's origin, root axes; v_i = [w; u] at its origin):
//   axes R_t R_i,  origin p_t + R_t o_i,  angular velocity R_t w,  velocity of the origin R_t u;
//   a force [n; f] in world axes about its origin:  pA_i -= [R_t^T n; R_t^T f]
//   (pA = v x* I v - f_ext, aba_steps.hpp).
#pragma once

#include "core/algorithms/world_kinematics.hpp"
#include "core/multibody/data.hpp"

namespace anthrodyn {

/// Pass 1's poses and velocities of the bodies [b, e) of one group, in world coordinates, and
/// where a force on them goes. Valid only inside GroupForceSource::groupForces.
class GroupPoses {
 public:
  /// W: the group's scratch (entry i - b for body i).
  GroupPoses(ArticulatedBody* W, int b) : W_(W), b_(b) {}
  /// Body i's origin in world coordinates.
  Vec3 origin(int i) const {
    const ArticulatedBody& B = body(i);
    const Transform& X = W_[B.root].X0;
    return X.r + X.E.transpose() * B.o;
  }
  /// Body i's pose and velocity in world coordinates (R_t R_i, p_t + R_t o_i, R_t w, R_t u).
  WorldMotion world(int i) const {
    const ArticulatedBody& B = body(i);
    const Transform& X = W_[B.root].X0;
    const Mat3 Rt = X.E.transpose();
    WorldMotion m;
    m.R.noalias() = Rt * B.R;
    m.r = X.r + Rt * B.o;
    m.w = Rt * B.v.head<3>();
    m.u = Rt * B.v.tail<3>();
    return m;
  }
  /// Adds the external force [n; f] (world axes, about body i's origin) to body i.
  void addForce(int i, const Vec3& n, const Vec3& f) {
    ArticulatedBody& B = W_[i - b_];
    const Mat3& E = W_[B.root].X0.E;  // world -> the root's axes
    B.pA.head<3>() -= E * n;
    B.pA.tail<3>() -= E * f;
  }

 private:
  const ArticulatedBody& body(int i) const { return W_[i - b_]; }
  ArticulatedBody* W_;
  int b_;
};

/// State-dependent external forces added inside hybridDynamics (see above).
class GroupForceSource {
 public:
  virtual ~GroupForceSource() = default;
  /// The forces on the bodies of group g (Data::groups), from pass 1's poses. Groups may be
  /// processed in parallel (Data::workers): an implementation writes only group g's state.
  virtual void groupForces(int g, GroupPoses& poses) = 0;
};

namespace detail {
/// After pass 1 of the bodies [b, e) of group g (scratch W, entry i - b for body i; parent
/// before child): each body's origin from its tree root's (B.o) and the root's entry
/// (B.root), then `source`'s forces into the bias forces (aba's and hybridDynamics' call).
inline void addGroupForces(const Model& model, ArticulatedBody* W, int b, int e, GroupForceSource& source, int g) {
  for (int i = b; i < e; ++i) {
    ArticulatedBody& B = W[i - b];
    const int p = model.parent[i];
    const ArticulatedBody* P = p < 0 ? nullptr : W + (p - b);
    B.o = P ? Vec3(P->o + B.d) : Vec3::Zero();
    B.root = P ? P->root : i - b;
  }
  GroupPoses poses(W, b);
  source.groupForces(g, poses);
}
}  // namespace detail

}  // namespace anthrodyn
