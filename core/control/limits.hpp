// Range-of-motion limits as one-sided constraints through the prescribed-dynamics solve
// (docs/control.md, "Range-of-motion limits"): the active set of one dynamics evaluation.
#pragma once

#include <vector>

#include "core/control/prescribed_dynamics.hpp"

namespace anthrodyn {

// A limit engages when its coordinate is beyond the bound and either moving outward faster
// than kLimitSlackV or beyond by more than kLimitSlackQ (docs/control.md). Without the slack,
// a DOF resting exactly at its bound (the knees and elbows of the neutral human) is pushed
// across it by rounding (1e-19 rad) on every step, engages, finds its constraint torque
// pulling at the rounding level, is released, and the step is solved twice.
constexpr double kLimitSlackQ = 1e-9;  ///< [rad or m]
constexpr double kLimitSlackV = 1e-6;  ///< [rad/s or m/s]

/// The limits of a model (Model::lower/upper) that are active in one evaluation: the
/// candidates (DOFs beyond a bound, found by engage) and which of them are held.
///
/// Which candidates hold is a linear complementarity problem (LCP): a held limit can only
/// push (its constraint force points inward), a released one must not leave faster than
/// its law (its acceleration, outward, at most the law's). engage() holds every candidate;
/// each pivot() after a solve flips one violator per group of trees; the solve is repeated
/// until pivot() finds none. The flip is by Murty's least-index rule, which terminates for a
/// positive-definite LCP matrix (here K = (M^-1) restricted to the candidates: distinct DOFs
/// of a tree). K is block-diagonal over the groups (treeGroups: the humans of a scene), so each
/// group is its own LCP: flipping the least-index violator of every group in the same pass
/// gives each group exactly the pivot sequence it would have alone, and a scene needs as many
/// solves as its most pivoting human instead of the sum over humans.
/// Releasing all pulling limits at once instead (one pass) is not enough when candidates
/// are coupled: releasing one changes what the others need, and a released DOF could then
/// accelerate outward beyond its bound unchecked (SimulatorControl.LimitsAreNeverExceeded...).
class LimitActiveSet {
 public:
  explicit LimitActiveSet(const Model& model);

  /// For every force-controlled DOF (not prescribed in `targets`) with a coordinate beyond a
  /// bound (with the slack above): prescribe the critically damped acceleration towards the
  /// bound, qdd = -2/Tl v - (q - bound)/Tl^2 (Tl [s]: the limit time constant). Forgets the
  /// previous active set first. Returns the number engaged (the candidates). No allocation.
  int engage(const Model& model, const VecX& q, const VecX& v, double Tl, DofTargets& targets);

  /// One least-index pivot per group of trees after a solve with accelerations qdd_solved
  /// and generalized forces tau_solved: in each group the first candidate (in DOF order) that
  /// violates complementarity is flipped -- a held limit whose constraint force tau_solved -
  /// targets.tau pulls (positive at an upper bound, negative at a lower) is released; a
  /// released one whose acceleration leaves faster than its law (beyond a rounding tolerance)
  /// is held again. Returns true if any was flipped (the evaluation must be solved again).
  /// No allocation.
  bool pivot(const VecX& qdd_solved, const VecX& tau_solved, DofTargets& targets);

  /// +1 upper bound active (held), -1 lower, 0 none.
  int side(int dof) const { return held_[dof] ? candidate_[dof] : 0; }

 private:
  std::vector<int> coordinate_;       ///< nv: q index of the DOF's coordinate, -1 if none
  std::vector<signed char> candidate_;  ///< nv: +1 beyond the upper bound, -1 the lower, 0 none
  std::vector<char> held_;            ///< nv: the candidate's limit is held (prescribed)
  VecX law_;                          ///< nv: the law's acceleration of each candidate
  std::vector<int> group_;            ///< nv: the group of trees (treeGroups) of the DOF's body
  std::vector<char> flipped_;         ///< per group: flipped in this pivot()
};

}  // namespace anthrodyn
