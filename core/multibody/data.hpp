// Data: the workspace of every algorithm, sized once from a Model (no allocation after).
//
// Each field names its shape and the algorithm (stage) that fills it. Body quantities
// are in body coordinates unless stated otherwise.
//
// What each algorithm leaves in Data after a call (everything else keeps its old contents):
//
// | call                       | per-body fields written                  | other outputs      |
// |----------------------------|------------------------------------------|--------------------|
// | forwardKinematics(q)       | Xj, Xup, X0, S (and vJ = c = 0)          |                    |
// | forwardKinematics(q, v)    | + vJ, c, v                               |                    |
// | forwardKinematics(q, v, a) | + a                                      |                    |
// | rnea / biasForces          | Xj, Xup, X0, S, vJ, c, v, a_g, f         | tau / bias         |
// | crba                       | Xj, Xup, S, Ic (and vJ = c = 0)          | M                  |
// | forwardDynamicsCrba        | as rnea and crba                         | bias, M, M_llt, qdd|
// | aba                        | none (per-body work in `scratch`)        | qdd                |
// | hybridDynamics             | none (per-body work in `scratch`)        | (its workspace)    |
// | computeMomentum/Energy/... | as forwardKinematics(q, v)               | mass, com, ...     |
//
// aba and hybridDynamics keep every per-body quantity of their three passes in `scratch`, a
// buffer for one group of trees (Data::groups) that the next group overwrites: a call streams
// only q, v, tau in and qdd out (docs/benchmarks.md has the cost per human against K).
// Callers that want poses, velocities or joint forces after a forward-dynamics call run
// forwardKinematics or rnea (the Simulator does).
#pragma once

#include <vector>

#include <Eigen/Cholesky>

#include "core/multibody/model.hpp"
#include "core/parallel/workers.hpp"

namespace anthrodyn {

using VecS = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;                ///< <= 6 entries, inline
using MatD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;   ///< <= 6x6, inline

/// One body of the articulated-body recursions (aba.hpp, hybrid.hpp) in its tree-aligned
/// frame: the axes of the tree's root body at the current instant, the origin at this body's
/// origin (aba.hpp says why). Only the first n columns of S, U and the top-left n x n of Dinv
/// are used (column-major, leading dimension 6 and n), n = the joint's DOF count (hybrid
/// dynamics: its force DOFs).
struct ArticulatedBody {  // (field order: pass 1's outputs first, then pass 2's)
  Mat3 R = Mat3::Identity();  ///< body axes in the root's axes (columns)
  Vec3 d = Vec3::Zero();      ///< body origin - parent origin, root axes
  /// with a GroupForceSource: body origin - the tree root's origin, root axes, and the scratch
  /// entry of the tree root (after pass 1, detail::addGroupForces; GroupPoses reads them)
  Vec3 o = Vec3::Zero();
  int root = 0;
  /// a tree root: its body_X_world, the pose of the tree-aligned frames' axes (pass 1)
  Transform X0;
  Motion v = Motion::Zero();  ///< velocity (pass 1)
  Motion c = Motion::Zero();  ///< velocity-product acceleration (S-dot qd); hybrid: + S_P qdd_P
  Motion a = Motion::Zero();  ///< acceleration, with the gravity offset (pass 3)
  Mat6 IA = Mat6::Zero();     ///< articulated-body inertia (not used when `rigid`)
  /// rigid: the composite rigid-body inertia of the body and its subtree (about its origin,
  /// root axes), in place of IA
  Inertia Ic;
  Force pA = Force::Zero();   ///< articulated-body bias force
  double S[36] = {};          ///< 6 x n motion subspace (hybrid: the force columns first)
  double U[36] = {};          ///< 6 x n: IA S
  double Dinv[36] = {};       ///< n x n: (S^T U)^-1 (free root: the Cholesky factor of IA, 6 x 6)
  double u[6] = {};           ///< n: tau - S^T pA
  int n = 0;                  ///< columns of S projected out of IA (joint DOFs; hybrid: force DOFs)
  bool angular = false;       ///< S has a zero linear half (revolute, universal, Euler, spherical)
  /// angular and n = 3 (S = [s; 0] spans every rotation): pass 2 and 3 use the closed form of
  /// aba_steps.hpp (ballBackwardStep, ballForwardStep) and keep U = [W = A^-1 B, s^-1], Dinv = A^-1, u = t there.
  bool ball = false;
  int col[6] = {};            ///< hybrid: joint column of S's column k (force columns, then prescribed)
  /// hybrid: every DOF of this body's subtree is prescribed (or welded), so the subtree moves
  /// as one rigid body relative to the parent's motion: pass 2 keeps its composite inertia in
  /// the ten numbers of Ic, not a 6 x 6 IA (aba_steps.hpp rigidCompositeToParent). aba: false.
  bool rigid = false;
};

/// Per-body constants of pass 1 of aba and hybridDynamics, taken from the Model when Data is
/// built (as Data::groups is): what a joint's kinematics would otherwise test on every call.
struct ArticulatedJointCode {
  signed char axis[3] = {-1, -1, -1};  ///< signedCoordinateAxisCode of rotation axis k (-1: a general axis)
  bool rotational = false;             ///< revolute, universal or Euler: S from Joint::rotateAxes
  bool tree_rotation = false;          ///< Xtree's E is not the identity
  bool principal = false;              ///< the body's Ibar is diagonal and h = (0, 0, h_z) (aba_steps.hpp)
};

struct Data {
  explicit Data(const Model& model);

  // ---- kinematics (forwardKinematics, also filled by rnea/crba) ------------------
  std::vector<Transform> Xj;   ///< nbodies: child_X_jointframe
  std::vector<Transform> Xup;  ///< nbodies: body_X_parent (Xj * Xtree)
  std::vector<Transform> X0;   ///< nbodies: body_X_world; world pose: R = X0.E^T, p = X0.r
  std::vector<MatS> S;         ///< nbodies: motion subspace (6 x nv_i)
  std::vector<Motion> vJ;      ///< nbodies: joint velocity S qd
  std::vector<Motion> c;       ///< nbodies: velocity-product acceleration c_J + v x vJ
  std::vector<Motion> v;       ///< nbodies: spatial velocity
  std::vector<Motion> a;       ///< nbodies: spatial acceleration (true, without gravity)

  // ---- rnea ------------------------------------------------------------------
  std::vector<Motion> a_g;  ///< nbodies: acceleration with the gravity offset a_0 = -g (RNEA)
  std::vector<Force> f;     ///< nbodies: spatial force transmitted by joint i from parent to body i
  VecX tau;                 ///< nv: generalized forces (rnea output)

  // ---- crba ------------------------------------------------------------------
  std::vector<Mat6> Ic;  ///< nbodies: composite rigid-body inertia
  /// nv x nv: joint-space inertia matrix (both triangles filled). Dense, so it is sized by
  /// the first crba() call, not by the constructor: a 1000-human scene (nv = 39000) would
  /// need 12 GB, and the O(N) algorithms never touch it. Later calls do not allocate.
  MatX M;
  Eigen::LLT<MatX> M_llt;  ///< factorisation workspace for forwardDynamicsCrba (sized on first use)
  VecX bias;             ///< nv: C(q, v) v + g(q) (biasForces)

  // ---- aba, hybridDynamics -----------------------------------------------------
  VecX qdd;  ///< nv: joint accelerations (aba / forwardDynamicsCrba output)
  /// Independent groups of bodies, from the Model at construction: bodies
  /// [groups[g], groups[g + 1]) form whole trees (no parent outside the group). The O(N)
  /// recursions run all their passes over one group before the next, so a scene of many
  /// humans is processed one human at a time with its workspace in cache.
  std::vector<int> groups;
  /// Per-body scratch of aba and hybridDynamics for the group being processed: entry k is
  /// body groups[g] + k (with workers: entry k of the block of the part processing it). Sized
  /// for the largest group (16 entries, ~24 kB, for a scene of humans) per part; its contents
  /// after a call are those of the last groups and are not an output.
  std::vector<ArticulatedBody> scratch;
  int scratch_stride = 0;  ///< entries of scratch per thread (the largest group)
  /// Threads that aba, hybridDynamics and the ground cull split the groups over
  /// (core/parallel/workers.hpp); nullptr: the calling thread only. Set by useWorkers.
  Workers* workers = nullptr;
  /// Split the O(N) recursions' groups over `w` (nullptr: none): scratch holds one block of
  /// scratch_stride entries per thread. Allocates; `w` must outlive its use here.
  void useWorkers(Workers* w);
  /// The scratch block of thread `part` (0: the calling thread's).
  ArticulatedBody* scratchOf(int part) { return scratch.data() + static_cast<std::size_t>(part) * scratch_stride; }
  std::vector<ArticulatedJointCode> joint_code;  ///< nbodies: from the Model at construction

  // ---- centre of mass, momentum, energy (computeMomentum / computeEnergy) ---------
  double mass = 0.0;
  Vec3 com = Vec3::Zero();    ///< world frame
  Vec3 vcom = Vec3::Zero();   ///< world frame
  Force h0 = Force::Zero();   ///< total momentum [angular about world origin; linear], world frame
  Vec3 L_com = Vec3::Zero();  ///< angular momentum about the CoM, world frame
  double kinetic = 0.0;
  double potential = 0.0;
};

}  // namespace anthrodyn
