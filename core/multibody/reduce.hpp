// Model reduction: a model with some DOFs locked (welded at their current value), in the
// shape of Pinocchio's buildReducedModel, plus the maps between the two models' states.
// The Simulator integrates the reduced model (docs/control.md, "Locked DOFs: a reduced model").
//
//  * A locked revolute/prismatic joint, or a universal/Euler joint with every axis locked,
//    becomes a weld: Xtree' = Xj(q_locked) Xtree.
//  * Welded bodies are merged into their parent (inertia transformed and added, children
//    re-attached with composed placements), so the recursions have fewer bodies.
//  * A partly locked universal/Euler joint becomes, with split_partial_joints, a chain of
//    its free axes (revolute, or universal for two adjacent free axes) through massless
//    links, with the locked axis rotations folded into the placements. Without it (for
//    methods that need positive-definite bodies: Lagrange) the joint is kept whole and its
//    locked DOFs stay in the state, marked kept_locked: the caller holds them by a
//    prescribed zero acceleration.
//
// The reduced Model is built through Model's API: each independent group of trees
// (Data::groups) with addBody, the groups joined by Model::concatenate.
#pragma once

#include <vector>

#include "core/multibody/forces.hpp"
#include "core/multibody/model.hpp"

namespace anthrodyn {

struct ReducedModel {
  Model model;                     ///< the reduced tree; DOF names and limits are the full model's
  std::vector<int> qmap;           ///< model.nq: reduced q index -> full q index
  std::vector<int> vmap;           ///< model.nv: reduced DOF -> full DOF
  std::vector<int> body;           ///< full nbodies: full body -> the reduced body carrying it
  std::vector<Transform> X_body;   ///< full nbodies: fullbody_X_reducedbody (constant while the locks hold)
  std::vector<char> kept_locked;   ///< model.nv: a locked DOF kept in the state (partly locked joint, not split)
  std::vector<int> coordinate;     ///< model.nv: reduced q index of the DOF's scalar coordinate, -1 if none
  bool identity = false;           ///< qmap and vmap are the identity (nothing welded): states map by copies
};

/// The model with the DOFs marked in `locked` (size full.nv; only DOFs with a scalar
/// coordinate may be locked) welded at their values in q (size full.nq). Allocates; throws
/// std::invalid_argument for wrong sizes or a locked DOF without a coordinate.
ReducedModel reduceModel(const Model& full, const std::vector<char>& locked, const VecX& q,
                         bool split_partial_joints);

/// The reduced state (qr: model.nq, vr: model.nv) from a full state. No allocation.
void gatherState(const ReducedModel& r, const VecX& q, const VecX& v, VecX& qr, VecX& vr);
/// Writes a reduced state back into the full state; locked coordinates and velocities are
/// left as they are. No allocation.
void scatterState(const ReducedModel& r, const VecX& qr, const VecX& vr, VecX& q, VecX& v);

/// Point forces on full-model bodies as spatial forces on the reduced bodies carrying them
/// (body coordinates, about the body origin). X0: the reduced bodies' poses (body_X_world,
/// forwardKinematics of r.model); out: r.model.nbodies() entries. No allocation.
void pointForcesOnReducedBodies(const ReducedModel& r, const std::vector<PointForce>& forces,
                                const std::vector<Transform>& X0, ExternalForces& out);

}  // namespace anthrodyn
