#include "core/mocap/nnls.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace anthrodyn {

double nnls(const MatX& A, const VecX& b, VecX& x) {
  const int m = static_cast<int>(A.rows()), n = static_cast<int>(A.cols());
  if (b.size() != m) throw std::invalid_argument("nnls: b has " + std::to_string(b.size()) + " rows, A " + std::to_string(m));
  if (!A.allFinite() || !b.allFinite()) throw std::invalid_argument("nnls: A and b must be finite");
  x.setZero(n);
  std::vector<bool> passive(n, false);
  VecX w = A.transpose() * b;  // negative gradient of |Ax - b|^2 / 2 at x = 0
  const double tol = 10.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, A.cwiseAbs().colwise().sum().maxCoeff()) *
                     std::max(1.0, b.cwiseAbs().maxCoeff());
  VecX z(n);
  std::vector<int> idx;
  for (int outer = 0; outer < 3 * n + 3; ++outer) {
    // Step 2-5: the most promising variable of the active (zero) set joins the passive set.
    int t = -1;
    double wmax = tol;
    for (int j = 0; j < n; ++j)
      if (!passive[j] && w[j] > wmax) wmax = w[j], t = j;
    if (t < 0) break;
    passive[t] = true;
    // Steps 6-11: least squares on the passive set, stepping back while it leaves x >= 0.
    while (true) {
      idx.clear();
      for (int j = 0; j < n; ++j)
        if (passive[j]) idx.push_back(j);
      MatX Ap(m, static_cast<int>(idx.size()));
      for (size_t k = 0; k < idx.size(); ++k) Ap.col(static_cast<int>(k)) = A.col(idx[k]);
      const VecX zp = Ap.colPivHouseholderQr().solve(b);
      z.setZero();
      bool ok = true;
      for (size_t k = 0; k < idx.size(); ++k) {
        z[idx[k]] = zp[static_cast<int>(k)];
        ok = ok && zp[static_cast<int>(k)] > 0.0;
      }
      if (ok) {
        x = z;
        break;
      }
      double alpha = 1.0;
      for (int j : idx)
        if (z[j] <= 0.0) alpha = std::min(alpha, x[j] / (x[j] - z[j]));
      x += alpha * (z - x);
      for (int j : idx)
        if (x[j] <= tol) passive[j] = false, x[j] = 0.0;
      bool any = false;
      for (int j = 0; j < n; ++j) any = any || passive[j];
      if (!any) break;
    }
    w = A.transpose() * (b - A * x);
  }
  return (A * x - b).norm();
}

}  // namespace anthrodyn
