// Non-negative least squares: min |A x - b| subject to x >= 0, by the active-set method of
// Lawson & Hanson (1974), *Solving Least Squares Problems*, ch. 23, algorithm NNLS.
// Used for the ground reaction split (core/mocap/ground_reaction.hpp), where x are the
// weights of friction-cone edges at the feet's contact points.
#pragma once

#include "core/spatial/spatial.hpp"

namespace anthrodyn {

/// Solves min |A x - b|_2, x >= 0 (A: m x n, b: m). Writes x (n); returns the residual
/// norm. The passive-set least-squares subproblems are solved by column-pivoting QR.
/// At most 3 n outer iterations (Lawson & Hanson's bound in practice); throws
/// std::invalid_argument on mismatched sizes or non-finite input.
double nnls(const MatX& A, const VecX& b, VecX& x);

}  // namespace anthrodyn
