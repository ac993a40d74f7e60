// Projected Gauss-Seidel over the Coulomb friction cones (docs/contact.md "Rigid model"), the
// solver of the velocity-level contact problem (Moreau 1988; Stewart & Trinkle 1996, the LCP
// of Anitescu & Potra 1997 with the cone instead of its polyhedral approximation):
//
//     w = G lambda + w0                       contact velocities after the step (3 per contact)
//     0 <= lambda_n  _|_  w_n - b_n >= 0      Signorini at velocity level, b_n the target
//     |lambda_t| <= mu lambda_n, and w_t = 0 while |lambda_t| < mu lambda_n (sticking), else
//     lambda_t opposes w_t (sliding): maximal dissipation, solved per contact
//
// One sweep visits the contacts in order and solves each one's 3 x 3 block with the others
// fixed (Jean 1999; Erleben 2007): first the normal,
//     lambda_n <- max(0, lambda_n - (w_n - b_n) / G_nn),
// then the tangent, lambda_t <- lambda_t - w_t / g with g the largest eigenvalue of the 2 x 2
// block G_tt, projected onto the disk of radius mu lambda_n (a scalar step, so that a sliding
// contact's fixed point has lambda_t opposite to w_t; G_tt^-1 w_t would tilt it). It stops when no impulse changed by more than tol * max(1e-3 N s,
// |lambda|_inf) in a sweep, or after max_iterations sweeps.
#pragma once

#include "core/spatial/spatial.hpp"

namespace anthrodyn {

struct PgsStats {
  int iterations = 0;      ///< sweeps done
  double residual = 0.0;   ///< largest impulse change of the last sweep [N s]
  bool converged = false;  ///< residual <= tol * max(1e-3, |lambda|_inf)
};

/// Solves the problem above for the first n contacts (G: top-left 3n x 3n; w0: 3n; b: n
/// normal targets; mu: n friction coefficients, 0 = frictionless). lambda (3n, [n, t1, t2]
/// per contact) holds the warm start on entry and the impulses on exit. No allocation.
PgsStats projectedGaussSeidel(const Eigen::Ref<const MatX>& G, const Eigen::Ref<const VecX>& w0,
                              const Eigen::Ref<const VecX>& b, const Eigen::Ref<const VecX>& mu, int n,
                              int max_iterations, double tol, Eigen::Ref<VecX> lambda);

/// The statistics of several independent problems (the contact islands) as one: the most sweeps,
/// the largest residual, converged if every one did. Start from PgsStats{0, 0, true}.
inline void combine(PgsStats& all, const PgsStats& one) {
  all.iterations = all.iterations > one.iterations ? all.iterations : one.iterations;
  all.residual = all.residual > one.residual ? all.residual : one.residual;
  all.converged = all.converged && one.converged;
}

}  // namespace anthrodyn
