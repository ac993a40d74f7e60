// Articulated-body algorithm: O(N) forward dynamics (RBDA Table 7.1).
//
// The frames. RBDA Table 7.1 writes every body's quantities in its own coordinates, so pass 2
// moves each articulated inertia to the parent's frame (IA_p += Xup^T Ia Xup, a 6 x 6
// congruence per body with a rotation and a translation, the largest single cost) and pass 3
// each acceleration down (a' = Xup a_p). Pinocchio 3's ABA in its world convention
// (abaWorldConvention in pinocchio/algorithm/aba.hxx) removes both transforms by writing
// everything in world coordinates about the world origin, at the price of expressing S and
// the rigid inertia in the world once per body in pass 1.
//
// Here each body's quantities are in its tree-aligned frame: the axes of the tree's root body
// at the current instant, the origin at the body's own origin (the same idea with the axes of
// one frame but per-body origins: Pinocchio's LOCAL_WORLD_ALIGNED, with the root's axes).
//   - Pass 1 rotates S and I_i into the root's axes (a 3 x 3 rotation of I, not a 6 x 6
//     congruence); the joint axes come out of the same rotation chain as the body pose, and
//     a rotational joint keeps S = [s; 0], so U = IA S reads only half of IA.
//   - Pass 2 moves Ia to the parent by a translation only (kernels::shiftToParent: nine
//     cross products, no 3 x 3 rotations), pass 3 moves a_p by a translation.
//   - Accuracy is that of the body-frame algorithm: lever arms are joint offsets. About a
//     common origin (the world's, or even the root's) a hand 0.8 m from the pelvis carries
//     inertia terms m r^2 ~ 100 times its own, and D = S^T IA S loses two digits to
//     cancellation (measured: ABA against CRBA 10x worse on the humanoid trees).
//   - In the root's axes a free root has S = 1, and gravity enters as a0 in its frame
//     (its Xup a0, RBDA sec. 5.3).
// The recursion itself is Featherstone's, line by line (aba_steps.hpp cites Table 7.1).
//
// Per-body work stays in Data::scratch, one group of trees (one human) at a time; a call
// reads q, v, tau and writes qdd only (data.hpp lists what each algorithm leaves in Data).
#pragma once

#include "core/algorithms/group_forces.hpp"
#include "core/multibody/data.hpp"
#include "core/multibody/forces.hpp"

namespace anthrodyn {

/// qdd = M^-1 (tau - C v - g + J^T fext).  q: nq, v: nv, tau: nv, fext: nbodies (body
/// coordinates, about the body origin) or nullptr. Writes data.qdd (and data.scratch) only:
/// no poses, velocities or forces are left in Data (forwardKinematics / rnea give them).
/// Returns data.qdd.
const VecX& aba(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& tau,
                const ExternalForces* fext = nullptr);

namespace detail {
/// Passes 1 and 2 of aba for the bodies [b, e) of one group (Data::groups): leaves the
/// articulated-body factorisation (R, d, S, IA, U, Dinv, u, pA per body) in data.scratch
/// (entry i - b for body i), as aba does before its pass 3. Used by aba and by the O(N)
/// impulse response of core/contact/delassus.hpp (RBDA sec. 7.3, the same IA, U, D reused),
/// and by hybridDynamics for a group with nothing prescribed. source: called for group g after
/// pass 1 (group_forces.hpp).
void abaFactorGroup(const Model& model, Data& data, int b, int e, const VecX& q, const VecX& v, const VecX& tau,
                    const ExternalForces* fext, const Motion& a0, int part = 0, GroupForceSource* source = nullptr,
                    int g = 0);
/// Pass 3 of aba for the bodies [b, e) of a group after abaFactorGroup (scratch W, entry i - b
/// for body i): the accelerations into qdd (entries model.idx_v of the group's bodies).
void abaAccelerationGroup(const Model& model, ArticulatedBody* W, int b, int e, double* qdd);
}  // namespace detail

}  // namespace anthrodyn
