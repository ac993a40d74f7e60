// Hybrid dynamics in O(N): some DOFs have a given force, the others a prescribed
// acceleration (Featherstone, RBDA sec. 9.2, "articulated-body hybrid dynamics").
//
// A prescribed DOF's acceleration is known, so inside the articulated-body recursion it
// behaves like part of the velocity-product term: c'_i = c_i + S_P qdd_P. Only the
// force DOFs S_F of a joint are projected out of the articulated inertia
// (IA - U_F D_F^-1 U_F^T, D_F = S_F^T IA S_F). After the acceleration pass the force
// transmitted across every joint is f_i = IA_i a_i + pA_i (the articulated-body equation
// of motion, RBDA sec. 7.2), and the required generalized force of a prescribed DOF is
// S_P^T f_i (RBDA sec. 9.2, the known-acceleration case of the hybrid problem).
//
// A subtree whose every DOF is prescribed projects nothing out anywhere: its articulated
// inertia is the composite rigid-body inertia of its bodies (as in CRBA, RBDA sec. 6.2), so
// pass 2 carries it in the ten numbers of a rigid-body inertia (m, h, Ibar), not a 6 x 6 --
// a human with every joint angle-controlled is one free root with such subtrees below.
//
// Joints may be split: any subset of a multi-DOF joint's columns can be prescribed.
#pragma once

#include <vector>

#include "core/algorithms/group_forces.hpp"
#include "core/multibody/data.hpp"
#include "core/multibody/forces.hpp"

namespace anthrodyn {

/// Workspace for hybridDynamics, sized once from a Model: its outputs. (The per-body work
/// is in Data::scratch, one group of trees at a time, as for aba.)
struct HybridWorkspace {
  explicit HybridWorkspace(const Model& model);
  VecX qdd;  ///< nv: all accelerations (prescribed ones = the desired values)
  VecX tau;  ///< nv: all generalized forces (force DOFs = the given ones, prescribed = required)
};

/// Hybrid dynamics. prescribed[k] != 0 marks DOF k as known-acceleration with value
/// qdd_des[k]; the other DOFs get force tau[k] (the entries of tau at prescribed DOFs
/// and of qdd_des at force DOFs are ignored). q: nq, v: nv, tau/qdd_des/prescribed: nv,
/// fext: nbodies (body coordinates) or nullptr. Fills ws.qdd and ws.tau; of Data it uses
/// only data.scratch (aba.hpp: the same recursion in each tree's reference frame).
/// torques = false: the forces of prescribed DOFs in subtrees whose every DOF is prescribed
/// (the human with all its joints angle-controlled: every joint) are not needed and not
/// computed -- ws.tau is NaN there, the accelerations are the same -- which saves pass 3 over
/// those bodies (an integrator's inner stages; Simulator).
/// source (or nullptr): forces computed from pass 1's poses, group by group, added to fext's
/// (group_forces.hpp; the Simulator's compliant ground contacts).
/// No allocation. Sizes are the caller's responsibility (checked by the Simulator).
void hybridDynamics(const Model& model, Data& data, HybridWorkspace& ws, const VecX& q, const VecX& v,
                    const VecX& tau, const VecX& qdd_des, const std::vector<char>& prescribed,
                    const ExternalForces* fext = nullptr, bool torques = true, GroupForceSource* source = nullptr);

/// The same with the base acceleration a0 given instead of gravity's offset gravityOffset(model)
/// = [0; -g] (RBDA sec. 5.3). a0 = 0 solves the problem without gravity, e.g. the velocity
/// change of an impulse at zero velocity and zero force (control/lock_impulse.hpp).
void hybridDynamics(const Model& model, Data& data, HybridWorkspace& ws, const VecX& q, const VecX& v,
                    const VecX& tau, const VecX& qdd_des, const std::vector<char>& prescribed,
                    const ExternalForces* fext, const Motion& a0, bool torques = true,
                    GroupForceSource* source = nullptr);

namespace detail {
/// Passes 1 and 2 of hybridDynamics for the bodies [b, e) of one group (Data::groups): leaves
/// the hybrid articulated-body factorisation in data.scratch (entry i - b for body i; S's force
/// columns first, B.n of them, B.col the joint columns; a body whose DOFs are all prescribed
/// has n = 0 and its whole IA rides on the parent, or with B.rigid, its whole subtree
/// prescribed, its composite rigid-body inertia B.Ic and no IA), as hybridDynamics does before
/// its pass 3.
/// source: called for group g after pass 1 (hybridDynamics).
/// Used by hybridDynamics and by the O(N) impulse response with prescribed DOFs of
/// core/contact/delassus.hpp (the factorisation depends on q and the prescribed set only).
void hybridFactorGroup(const Model& model, Data& data, int b, int e, const VecX& q, const VecX& v, const VecX& tau,
                       const VecX& qdd_des, const std::vector<char>& prescribed, const ExternalForces* fext,
                       const Motion& a0, int part = 0, GroupForceSource* source = nullptr, int g = 0);
}  // namespace detail

}  // namespace anthrodyn
