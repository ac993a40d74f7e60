// Poses and velocities of single bodies in world axes, for contact and point-force queries
// (core/contact/ground_cull.hpp): forward kinematics (RBDA sec. 4.1) without the motion
// subspace, c_J, Xj and Xup that the body-frame recursions need.
//
// Per body i with parent p, in world axes (R = the body's axes as columns, r = its origin,
// w = its angular velocity, u = the velocity of the point at its origin):
//   revolute, universal and Euler joints (Xj.r = 0):
//     R_i = R_p Xtree^T R(a_0, q_0) ... R(a_{n-1}, q_{n-1})    (Joint::rotateAxes in world axes,
//                                                              two columns per coordinate axis)
//     d   = R_p Xtree.r,  r_i = r_p + d
//     w_i = w_p + sum_k qd_k s_k,  s_k = axis k in world axes
//     u_i = u_p + w_p x d
//   other joints (free, prismatic, spherical): Joint::calc in body coordinates, X0_i = Xup X0_p,
//   v_i = Xup v_p + vJ (RBDA Table 5.1's first loop), then R, r, w, u from them.
// data.X0[i] = (R_i^T, r_i) is written as forwardKinematics writes it, equal up to rounding
// (tests/test_kinematics.cpp); no other Data field is written (the body velocity is W's only).
#pragma once

#include "core/multibody/data.hpp"

namespace anthrodyn {

/// A body's pose and velocity in world axes.
struct WorldMotion {
  Mat3 R = Mat3::Identity();  ///< columns: the body's axes in world coordinates
  Vec3 r = Vec3::Zero();      ///< body origin [m]
  Vec3 w = Vec3::Zero();      ///< angular velocity [rad/s]
  Vec3 u = Vec3::Zero();      ///< velocity of the point at the body origin [m/s]
};

/// Body i's WorldMotion into W[i] and its pose into data.X0[i], from its parent's W[p], which
/// must be current. W: nbodies entries. No allocation.
void worldPoseVelocityStep(const Model& model, Data& data, int i, const VecX& q, const VecX& v, WorldMotion* W);

}  // namespace anthrodyn
