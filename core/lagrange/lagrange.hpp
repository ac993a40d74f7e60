// Forward dynamics in maximal coordinates with Lagrange multipliers, factored in linear
// time (Baraff 1996, "Linear-time dynamics using Lagrange multipliers", SIGGRAPH 96), plus
// constraints outside the tree by a Schur complement (Faure 1999). See docs/lagrange.md.
//
// Unknowns. Every body i has 6 acceleration unknowns a_i (body coordinates, with the
// gravity offset of RNEA: a_i = true acceleration + X0_i [0; -g]). Joint i (parent p ->
// body i) is a bilateral constraint with m_i = 6 - nv_i rows. With S_i the motion subspace
// (child coordinates) we pick the dual force bases
//     [F_i  T_i] = [S_i  S_i_perp]^-T     so that   F^T S = 1,  T^T S = 0,
// T_i (6 x m_i) spans the constraint forces and F_i (6 x nv_i) maps joint torques to
// spatial forces (power tau . qd = (F tau) . (S qd), and S^T F tau = tau as RNEA's
// tau = S^T f). The rows are the complement of S at the current q (RBDA eq. 3.33):
//     T_i^T (a_i - Xup_i a_p) = T_i^T c_i,      c_i = c_J + v_i x (S qd)   (Table 5.1)
// so universal and Euler joints carry their S(q)-dependent c_J exactly.
//
// Forces. Body i: I_i a_i + v_i x* I_i v_i = fext_i + f_i - sum_children Xup_c^T f_c, with
// the joint force f_i = T_i lambda_i + F_i tau_i (parent -> child, child coordinates, the
// same quantity as RNEA's Data::f). The system  [M J^T; J 0] [a; -lambda] = [f; r]  is
// ordered by the tree (bodies and joints as the nodes of Baraff's graph, children
// before parents) and block LDL^T-factored with no fill-in in O(N).
//
// Prescribed DOFs ("joint DOF k has acceleration a_k") become extra rows of their own
// joint's block (column F_k added to T_i), so they stay inside the O(N) tree; their
// multiplier is the extra torque needed, reported in jointTorques().
//
// Extra constraints (loops, world pins, trajectories: lagrange_constraints.hpp) add l rows
// G. Faure's split: Y = H^-1 G^T by l tree solves, the l x l Schur complement G Y by a
// dense LDL^T, then x = x0 - Y mu. Cost O(l N + l^3) per call.
//
// Allocation: everything is sized in the constructor (and when constraints are added or
// removed); forwardDynamics allocates nothing.
#pragma once

#include <vector>

#include <Eigen/Cholesky>

#include "core/lagrange/constraints.hpp"
#include "core/multibody/data.hpp"
#include "core/multibody/forces.hpp"

namespace anthrodyn {

/// Dual bases of joint J at motion subspace S (6 x nv, child coordinates): F (6 x nv,
/// F^T S = 1) maps joint torques to spatial forces, T (6 x (6 - nv), T^T S = 0) spans the
/// constraint forces, and F^T T_perp = 0 for the complement T_perp used (see the header
/// comment). Revolute/prismatic: T = the orthonormal complement; universal/Euler: from the
/// inverse of [s0 s1 (s0 x s1 or s2)] (singular in gimbal lock).
void jointForceBases(const Joint& J, const MatS& S, MatS& F, MatS& T);

/// The S(q)-dependent entries of the bases of a universal or Euler joint (F's angular rows,
/// and for a universal joint T's rotational column), the rest as jointForceBases left them.
void updateRotationalBases(const Joint& J, const MatS& S, MatS& F, MatS& T);
/// The same from the angular parts s[0..nv) of S's columns (nv = 2 or 3).
void updateRotationalBases(int nv, const Vec3* s, MatS& F, MatS& T);
/// jointForceBases of a revolute (n = 1), universal (2) or Euler (3) joint from the angular
/// parts sc[0..n) of S's columns (S = [sc_k; 0], child coordinates): all of F and T.
void rotationalForceBases(int n, const Vec3* sc, MatS& F, MatS& T);

/// Coefficients of the Baumgarte stabilisation (Baumgarte 1972) used for extra constraint
/// rows and (in maximal coordinates) for joint rows:  phidd + 2 alpha phid + beta^2 phi = 0.
struct Baumgarte {
  double alpha = 20.0;  ///< [1/s]
  double beta = 20.0;   ///< [1/s]; alpha = beta = critically damped, time constant 1/beta
};

class LagrangeDynamics {
 public:
  /// Sizes the workspace. Throws std::invalid_argument if a body has no positive-definite
  /// spatial inertia (a massless body makes Baraff's body block singular; the readers fold
  /// massless links into their neighbours where that is exact, multibody/fold.hpp; what is
  /// left needs ABA or CRBA -- the message names the body and says so).
  explicit LagrangeDynamics(const Model& model);

  /// Joint accelerations (reduced coordinates, size nv) from the maximal-coordinate solve.
  /// q: nq, v: nv, tau: nv, fext: nbodies (body coordinates, about the body origin) or null.
  /// Extra constraints are evaluated at time 0.
  const VecX& forwardDynamics(const Model& model, const VecX& q, const VecX& v, const VecX& tau,
                              const ExternalForces* fext = nullptr);
  /// The same at time t (for trajectory constraints).
  const VecX& forwardDynamics(const Model& model, const VecX& q, const VecX& v, const VecX& tau, double t,
                              const ExternalForces* fext = nullptr);

  /// nbodies: the spatial force each joint transmits parent -> child, body coordinates
  /// (as RNEA's Data::f): T lambda + F tau.
  const std::vector<Force>& jointForces() const { return fjoint_; }
  /// nv: S^T f per DOF: tau, plus for prescribed DOFs the torque their multiplier adds.
  const VecX& jointTorques() const { return jtau_; }
  /// nbodies: true spatial accelerations of the bodies (no gravity offset), body coordinates.
  const std::vector<Motion>& bodyAccelerations() const { return abody_; }
  /// Multipliers of the extra constraint rows (size numConstraintRows(), in the order the
  /// constraints were added): the generalized force is G^T lambda, i.e. for a point row
  /// the force [N] along that world axis on body B (and its opposite on A); for an
  /// orientation row the torque [N m] about that world axis.
  const VecX& constraintForces() const { return lambda_extra_; }

  // ---- Faure-style extra constraints ----------------------------------------------------
  /// Adds a constraint (checked against the model); returns its id.
  int addConstraint(const ExtraConstraint& c);
  /// Point pA on A coincides with pB on B (axes: world-axis mask, default all three).
  int addLoopPoint(int bodyA, const Vec3& pA, int bodyB, const Vec3& pB, unsigned axes = 7u);
  /// Rigid loop closure: pA ~ pB and R_A^T R_B = R_AB.
  int addLoopWeld(int bodyA, const Vec3& pA, int bodyB, const Vec3& pB, const Mat3& R_AB);
  /// Body point pinned to a world point.
  int addWorldPin(int body, const Vec3& p_body, const Vec3& p_world);
  /// Non-stationary: a body point follows traj(t) / the body's orientation follows traj(t).
  int addPointTrajectory(int body, const Vec3& p_body, PointTrajectory traj);
  int addOrientationTrajectory(int body, OrientationTrajectory traj);
  /// Throws std::invalid_argument for an unknown id.
  void removeConstraint(int id);
  void clearConstraints();
  int numConstraintRows() const { return l_; }
  /// The extra constraints, in the order added.
  const std::vector<ExtraConstraint>& constraints() const { return extra_; }
  void setBaumgarte(const Baumgarte& b);
  const Baumgarte& baumgarte() const { return baumgarte_; }

  // ---- prescribed DOFs (hybrid dynamics / acceleration control) --------------------------
  /// Row "qdd[dof] = qdd_target". dof in [0, nv), target finite.
  void prescribeAcceleration(int dof, double qdd_target);
  void releaseDof(int dof);
  void releaseAllDofs();
  bool isPrescribed(int dof) const;

  // ---- maximal-coordinate interface (used by MaximalSimulator, maximal.hpp) ---------------
  /// Assemble and factor at a body state: poses X0 (body_X_world), twists vb (body
  /// coordinates), joint coordinates q (nq) fitted to the relative poses, and the pose
  /// error twist e_i of each joint (child coordinates, actual = model o exp(e)).
  void assembleMaximal(const Model& model, const std::vector<Transform>& X0, const std::vector<Motion>& vb,
                       const VecX& q, const std::vector<Motion>& joint_error, const VecX& tau, double t,
                       const ExternalForces* fext);
  /// Accelerations of the assembled system with Baumgarte terms on joint and extra rows.
  /// Returns the true body accelerations (nbodies, body coordinates).
  const std::vector<Motion>& solveAccelerations();
  /// Mass-weighted least-change correction delta (nbodies body twists) that removes the
  /// first-order constraint error of the assembled state: position level
  /// (J delta = -phi) or velocity level (J delta = -phidot).
  const std::vector<Motion>& solveProjection(bool velocity_level);

 private:
  struct BodyWork;
  void checkModel(const Model& model) const;
  void resizeExtra();
  void bodyKinematics(const Model& model, int i, const VecX& q, const VecX& v);
  void constraintBasis(const Model& model, int i, const MatS& T, BodyWork& b) const;
  void assembleBody(const Model& model, int i, const VecX& tau, const ExternalForces* fext);
  void assembleExtraRows(double t);
  void invertLeafPivots(const Model& model);
  void factor(int b0, int b1);
  void treeSolve(double* xb, double* xc, int b0, int b1) const;
  void faureSolve(const VecX& r_extra);
  void finishOutputs(const Model& model, const VecX& tau, int b0, int b1);
  void forwardGroups(const Model& model, const VecX& q, const VecX& v, const VecX& tau, const ExternalForces* fext);

  int N_ = 0;
  int nv_ = 0;
  /// Gravity offset a_0 = -g of the model of the last assembly. A value, not a pointer to the
  /// model: like Data, this workspace is sized from a model and is passed the model on
  /// every call, so a model that moves (the Simulator rebuilds its reduced model) cannot
  /// leave it dangling.
  Motion a0_ = Motion::Zero();

  // ---- scene-sized state: X0, v of data_ only with extra constraints (their rows need them),
  // groups and joint codes; the per-call kinematics, bases and pivots live in a Work, below
  Data data_;
  std::vector<int> parent_;  ///< nbodies
  std::vector<int> nT_;       ///< nbodies: number of T columns (6 - nv_i)
  std::vector<int> nP_;       ///< nbodies: number of prescribed DOFs of the joint
  std::vector<int> dof_body_; ///< nv: body whose joint owns the DOF
  std::vector<VecS> perr_;    ///< nbodies: m_i position error of the rows (maximal path; 0 for prescribed rows)
  std::vector<VecS> verr_;    ///< nbodies: m_i velocity error of the rows (maximal path)
  std::vector<char> leaf_;        ///< nbodies: no children (D_i = M_i at every call)
  std::vector<char> rotational_;  ///< nbodies: C = [0 Ca; 1 0] (all but prismatic and free joints)
  bool baumgarte_tree_ = false;           ///< joint rows carry Baumgarte terms (maximal path)
  /// A body pivot's inverse blocks (kernels::invertPivot).
  struct Pivot {
    Mat6 Dinv;
    Mat3 Ainv, W, Sl;
  };
  /// The leaves' pivots (D_i = M_i at every call), inverted once in the constructor, one per
  /// leaf in body order (leaf_pivot_of_[i]: body i's entry, -1 for other bodies): read by
  /// forwardGroups, packed so that a group reads 504 B a leaf and not whole Work entries.
  std::vector<Pivot> leaf_pivot_;
  std::vector<int> leaf_pivot_of_;  ///< nbodies
  /// The per-body quantities of one call that are not outputs, for the bodies
  /// [base, base + size): entry k is body base + k. full_ holds the whole scene (the maximal
  /// path and extra constraints factor once and solve more than once over it); group_ one
  /// group of trees (Data::groups), which forwardDynamics without extra rows runs through
  /// all its passes before the next, as aba does with Data::scratch. Everything a call
  /// computes per body but the outputs (qdd_, fjoint_, jtau_, abody_) is here -- kinematics,
  /// bases, rows, pivots, solution -- so that at K = 1000 humans a call's memory traffic is
  /// its inputs (model, q, v, tau) and outputs, as aba's.
  /// After forwardDynamics without extra rows, group_ holds the last group's entries (full_
  /// only the leaves' constant pivots, or everything if the model is one group); after
  /// assembleMaximal / solve*, or forwardDynamics with extra rows, full_ holds every body's.
  struct BodyWork {
    Transform Xup; ///< body_X_parent at q
    Motion v;     ///< body velocity (body coordinates)
    Motion c;     ///< c_J + v x vJ (RBDA Table 5.1)
    MatS F;       ///< 6 x nv_i torque-force basis at S(q) (jointForceBases)
    MatS C;       ///< 6 x m_i constraint-force basis [T, F columns of prescribed DOFs] at S(q)
    Mat6 D;       ///< body pivot block M_i + sum K Nc^-1 K^T (non-leaves)
    Mat6 Dinv;    ///< D_i^-1 (block inverse; leaves: leaf_pivot_'s copy)
    Mat6 Ninv;    ///< Nc^-1 (top-left m_i x m_i), Nc = C^T D^-1 C = -(joint pivot block)
    Mat3 Ainv;    ///< inverse of D_i's angular block A
    Mat3 W;       ///< A^-1 B (B: D_i's angular-linear block)
    Mat3 Sl;      ///< Schur complement D_ll - B^T A^-1 B = ((D^-1)_ll)^-1
    Vec6 r;       ///< m_i right-hand side (no stabilisation; entries beyond m_i unused)
    Force fknown; ///< applied forces (fext, actuation, -v x* I v)
    Force fact;   ///< actuation F tau of the joint (child coordinates)
    Vec3 g;       ///< linear part of the gravity offset X0_i a0 = [0; g_i] (body coordinates)
  };
  struct Work {
    int base = 0;
    std::vector<BodyWork> body;  ///< entry k: body base + k
    VecX xb;                     ///< 6 per body: body accelerations a_i (with gravity offset)
    VecX xc;                     ///< 6 per body: -lambda_i (first m_i entries)
    void resize(int n);
    BodyWork& at(int i) { return body[i - base]; }
    const BodyWork& at(int i) const { return body[i - base]; }
    double* xbAt(int i) { return xb.data() + 6 * (i - base); }  ///< body i's 6 entries of xb
    double* xcAt(int i) { return xc.data() + 6 * (i - base); }
  };
  Work full_, group_;
  /// The Work of the pass being run: set by every entry point (forwardDynamics, assembleMaximal,
  /// solveAccelerations, solveProjection), so a copied or moved object never uses its source's.
  Work* w_ = &full_;
  // ---- extra constraints (Faure) -------------------------------------------------------------
  std::vector<ExtraConstraint> extra_;
  std::vector<int> extra_id_;
  int next_id_ = 0;
  int l_ = 0;
  std::vector<ConstraintRow> rows_;  ///< l
  MatX Yb_, Yc_;                     ///< 6N x l: H^-1 G^T (body and joint parts)
  MatX schur_;                       ///< l x l: G H^-1 G^T
  Eigen::LDLT<MatX> schur_ldlt_;
  VecX r_extra_, mu_;                ///< l
  Baumgarte baumgarte_;
  double time_ = 0.0;
  // ---- prescribed DOFs -----------------------------------------------------------------------
  std::vector<char> prescribed_;  ///< nv
  VecX presc_acc_;                ///< nv
  // ---- outputs -------------------------------------------------------------------------------
  VecX qdd_;
  std::vector<Force> fjoint_;
  VecX jtau_;
  std::vector<Motion> abody_;
  std::vector<Motion> delta_;
  VecX lambda_extra_;
};

}  // namespace anthrodyn
