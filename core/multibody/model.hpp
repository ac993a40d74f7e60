// Model: an immutable kinematic tree (or forest) of rigid bodies.
//
// Bodies are added in topological order (a parent always precedes its children), so
// every algorithm is a plain forward and/or backward loop over body indices (RBDA's
// "regular numbering", sec. 4.1.2). Any number of bodies may have parent -1 (the
// world): several independent floating trees need no special case.
//
// Build a model with addBody(), then treat it as const: algorithms take `const Model&`
// and write only into a `Data` workspace sized once from the model.
#pragma once

#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/multibody/joint.hpp"
#include "core/spatial/spatial.hpp"

namespace anthrodyn {

/// Visual ellipsoid attached to a body (for viewers; no effect on dynamics).
struct Visual {
  bool present = false;
  Vec3 center = Vec3::Zero();     ///< ellipsoid centre in the body frame [m]
  Vec3 semi_axes = Vec3::Zero();  ///< semi-axes along the body frame's x, y, z [m]
};

class Model;

/// Independent groups of bodies: bodies [g[k], g[k + 1]) form whole trees (no parent outside
/// the group); g starts with 0 and ends with nbodies. Data::groups (the O(N) recursions run
/// one group at a time) and reduceModel (one group at a time) use it.
std::vector<int> treeGroups(const Model& model);
/// The group (treeGroups index) of every body: nbodies entries.
std::vector<int> bodyGroups(const Model& model);

class Model {
 public:
  // ---- per body (size nbodies()) ------------------------------------------------
  std::vector<int> parent;              ///< parent body index, -1 = world
  std::vector<Joint> joints;            ///< joint between parent and this body
  std::vector<Transform> Xtree;         ///< jointframe_X_parent: joint frame placement on the parent
  std::vector<Inertia> inertia;         ///< spatial inertia in the body frame
  std::vector<int> idx_q;               ///< first index of this joint in q
  std::vector<int> idx_v;               ///< first index of this joint in v
  std::vector<int> root;                ///< index of the root body of this body's tree
  std::vector<std::string> body_names;  ///< unique
  std::vector<std::string> joint_names; ///< unique
  std::vector<Visual> visuals;

  // ---- per velocity DOF (size nv) ---------------------------------------------
  std::vector<std::string> dof_names;  ///< unique
  std::vector<int> dof_body;           ///< body whose joint owns this DOF
  VecX lower;  ///< position limit [rad or m] for DOFs with a scalar coordinate; -inf otherwise
  VecX upper;  ///< position limit; +inf otherwise

  Vec3 gravity = Vec3(0.0, 0.0, -9.81);  ///< world frame, z up [m/s^2]

  int nq = 0;
  int nv = 0;
  int nbodies() const { return static_cast<int>(parent.size()); }

  /// Append a body. `parent_body` must be -1 or an existing body. `dof` may give one
  /// name per velocity DOF; empty = joint name + "_0", "_1", ...  Returns the body index.
  /// Throws std::invalid_argument with a message naming the offending argument.
  int addBody(int parent_body, const Joint& joint, const Transform& placement, const Inertia& I,
              const std::string& body_name, const std::string& joint_name,
              const std::vector<std::string>& dof = {});

  /// The models of `parts` one after another as one model (a forest): bodies, q and v are
  /// renumbered, every part's roots stay roots, limits and visuals are kept. Names must be
  /// unique across all parts, checked by sorting them (O(n log n), where addBody's linear
  /// lookups would make a 1000-human scene quadratic); a duplicate throws
  /// std::invalid_argument naming it. Every part must have the same gravity (the result's;
  /// the default for no parts). Pass the parts with std::move to move their names.
  static Model concatenate(std::vector<Model> parts);

  /// Set position limits of one DOF (a DOF with a scalar coordinate: revolute, prismatic,
  /// universal and Euler joints).
  void setLimits(int dof, double lo, double hi);
  /// True if DOF `dof` has a scalar coordinate q[qIndexOfDof(dof)] (angle or displacement).
  bool dofHasCoordinate(int dof) const;
  /// Index in q of a DOF's coordinate, or -1 for DOFs without one (spherical, free).
  int qIndexOfDof(int dof) const;

  /// Lookup by name; -1 if absent.
  int bodyIndex(const std::string& name) const;
  int jointIndex(const std::string& name) const;
  int dofIndex(const std::string& name) const;

  /// Children of body i in increasing order.
  std::vector<int> children(int i) const;
  /// Total mass.
  double totalMass() const;

  // ---- configuration space -----------------------------------------------------
  VecX neutral() const;
  VecX randomConfiguration(std::mt19937& rng) const;
  /// qout = q (+) v*dt, joint by joint on the configuration manifold. qout may alias q.
  void integrate(const VecX& q, const VecX& v, double dt, VecX& qout) const;
  /// v with q1 = q0 (+) v.
  void difference(const VecX& q0, const VecX& q1, VecX& v) const;
  /// Lie-group RK4 helper: du/dt for displacement u and velocity xi (see Joint::dexpInv).
  void dexpInv(const VecX& u, const VecX& xi, VecX& out) const;
  void normalize(VecX& q) const;

  /// Throw std::invalid_argument unless q has size nq, is finite and its quaternions are
  /// unit to within `quat_tol`. `what` names the argument in the message.
  void checkConfiguration(const VecX& q, const std::string& what = "q", double quat_tol = 1e-6) const;
  /// Throw unless x has size n and is finite.
  static void checkVector(const VecX& x, int n, const std::string& what);
};

}  // namespace anthrodyn
