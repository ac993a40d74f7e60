#include "core/contact/broad_phase.hpp"

#include <numeric>

namespace anthrodyn {

SweepAndPrune::SweepAndPrune(int n, int max_pairs) : order_(n), pairs_(max_pairs) {
  std::iota(order_.begin(), order_.end(), 0);
}

void SweepAndPrune::sortAlongX(const std::vector<Aabb>& boxes, int n) {
  // Insertion sort of the persistent order: nearly sorted from the last call.
  for (int k = 1; k < n; ++k) {
    const int idx = order_[k];
    const double key = boxes[idx].lo.x();
    int m = k - 1;
    while (m >= 0 && boxes[order_[m]].lo.x() > key) {
      order_[m + 1] = order_[m];
      --m;
    }
    order_[m + 1] = idx;
  }
}

}  // namespace anthrodyn
