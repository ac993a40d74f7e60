#include "core/contact/pgs.hpp"

#include <algorithm>
#include <cmath>

namespace anthrodyn {

PgsStats projectedGaussSeidel(const Eigen::Ref<const MatX>& G, const Eigen::Ref<const VecX>& w0,
                              const Eigen::Ref<const VecX>& b, const Eigen::Ref<const VecX>& mu, int n,
                              int max_iterations, double tol, Eigen::Ref<VecX> lambda) {
  PgsStats st;
  const int m = 3 * n;
  if (n == 0) {
    st.converged = true;
    return st;
  }
  for (int k = 0; k < n; ++k) {  // a warm start inside the cone
    double& ln = lambda[3 * k];
    ln = std::max(ln, 0.0);
    const Eigen::Vector2d lt = lambda.segment<2>(3 * k + 1);
    const double r = mu[k] * ln, nt = lt.norm();
    if (nt > r) lambda.segment<2>(3 * k + 1) = nt > 0.0 ? Eigen::Vector2d(lt * (r / nt)) : Eigen::Vector2d::Zero();
  }
  for (int it = 0; it < max_iterations; ++it) {
    double change = 0.0;
    for (int k = 0; k < n; ++k) {
      const int r = 3 * k;
      // normal: the row's velocity with every other impulse fixed
      const double Gnn = G(r, r);
      if (!(Gnn > 0.0)) continue;  // no mobility along this normal
      double wn = w0[r] + G.row(r).head(m).dot(lambda.head(m));
      const double ln_old = lambda[r];
      const double ln = std::max(0.0, ln_old - (wn - b[k]) / Gnn);
      lambda[r] = ln;
      change = std::max(change, std::abs(ln - ln_old));
      // tangent: 2 x 2 block solve, then onto the disk of radius mu lambda_n
      const Eigen::Vector2d lt_old = lambda.segment<2>(r + 1);
      if (mu[k] > 0.0) {
        Eigen::Vector2d wt(w0[r + 1] + G.row(r + 1).head(m).dot(lambda.head(m)),
                           w0[r + 2] + G.row(r + 2).head(m).dot(lambda.head(m)));
        // The step lambda_t - w_t / g with g the largest eigenvalue of the 2 x 2 block: its fixed
        // point on the disk's edge has lambda_t opposite to w_t (maximal dissipation); a step
        // with the full G_tt^-1 would rotate lambda_t away from -w_t when G_tt is anisotropic.
        const double a = G(r + 1, r + 1), d = G(r + 2, r + 2), c = 0.5 * (G(r + 1, r + 2) + G(r + 2, r + 1));
        const double g = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + c * c);
        Eigen::Vector2d lt = lt_old;
        if (g > 0.0) lt -= wt / g;
        const double radius = mu[k] * ln, nt = lt.norm();
        if (nt > radius) lt *= radius / nt;
        lambda.segment<2>(r + 1) = lt;
      } else {
        lambda.segment<2>(r + 1).setZero();
      }
      change = std::max(change, (lambda.segment<2>(r + 1) - lt_old).cwiseAbs().maxCoeff());
    }
    st.iterations = it + 1;
    st.residual = change;
    if (change <= tol * std::max(1e-3, lambda.head(m).cwiseAbs().maxCoeff())) {
      st.converged = true;
      break;
    }
  }
  return st;
}

}  // namespace anthrodyn
