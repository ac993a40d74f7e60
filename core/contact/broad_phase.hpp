// Broad phase: sort and sweep over world-axis bounding boxes (Baraff 1992, "Dynamic simulation
// of non-penetrating rigid bodies", ch. 7; Cohen et al. 1995, I-COLLIDE), so that n shapes do
// not pay for n^2 narrow-phase tests. The boxes are kept sorted along x between calls: shapes
// move little per step, so the insertion sort is O(n) in practice (O(n^2) once, on the first call).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core/spatial/spatial.hpp"

namespace anthrodyn {

struct Aabb {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
};

class SweepAndPrune {
 public:
  /// Room for n boxes and max_pairs candidate pairs (both sized once).
  SweepAndPrune(int n = 0, int max_pairs = 0);

  /// The pairs (i, j), i < j, of boxes[0..n) that overlap on all three axes and pass
  /// allowed(i, j), into pairs() (at most the capacity; the rest are counted in overflow()).
  /// No allocation.
  template <class Allowed>
  int update(const std::vector<Aabb>& boxes, int n, Allowed&& allowed);

  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }
  int pairCount() const { return count_; }
  /// Overlapping allowed pairs that did not fit in the last update.
  long overflow() const { return overflow_; }

 private:
  void sortAlongX(const std::vector<Aabb>& boxes, int n);

  std::vector<int> order_;                 ///< box indices sorted by lo.x
  std::vector<std::pair<int, int>> pairs_;  ///< capacity max_pairs
  int count_ = 0;
  long overflow_ = 0;
};

template <class Allowed>
int SweepAndPrune::update(const std::vector<Aabb>& boxes, int n, Allowed&& allowed) {
  sortAlongX(boxes, n);
  count_ = 0;
  overflow_ = 0;
  const int cap = static_cast<int>(pairs_.size());
  for (int k = 0; k < n; ++k) {
    const Aabb& a = boxes[order_[k]];
    for (int m = k + 1; m < n; ++m) {
      const Aabb& b = boxes[order_[m]];
      if (b.lo.x() > a.hi.x()) break;  // sorted by lo.x: no later box reaches back
      if (b.lo.y() > a.hi.y() || a.lo.y() > b.hi.y() || b.lo.z() > a.hi.z() || a.lo.z() > b.hi.z()) continue;
      int i = order_[k], j = order_[m];
      if (i > j) std::swap(i, j);
      if (!allowed(i, j)) continue;
      if (count_ < cap)
        pairs_[count_++] = {i, j};
      else
        ++overflow_;
    }
  }
  return count_;
}

}  // namespace anthrodyn
