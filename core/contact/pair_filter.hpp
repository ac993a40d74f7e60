// Which segment pairs may touch (docs/contact.md "Geometry"): segments of different trees
// (humans) always; segments of one tree only if they are not adjacent (parent and child) and
// their shapes do not overlap in the model's neutral pose. The drawn ellipsoids of the
// standing human overlap there (forearm-thigh and hand-thigh by up to ~11 cm, upper arm-trunk):
// a body at rest in its neutral pose has no self-contact. Computed once on the full model.
#pragma once

#include <utility>
#include <vector>

#include "core/contact/shapes.hpp"

namespace anthrodyn {

class PairFilter {
 public:
  PairFilter() = default;
  PairFilter(const Model& full, const ContactShapes& shapes);

  /// Full-model bodies a != b: may their segment shapes touch? self: same-tree pairs are
  /// wanted (self-collision); other: pairs of different trees are wanted.
  bool allowed(int a, int b, bool self, bool other) const {
    if (tree_[a] != tree_[b]) return other;
    return self && !excluded(a, b);
  }
  bool excluded(int a, int b) const;
  /// The excluded same-tree body pairs (a < b), sorted.
  const std::vector<std::pair<int, int>>& excludedPairs() const { return excluded_; }
  /// Of those, the pairs excluded because their shapes overlap in the neutral pose.
  const std::vector<std::pair<int, int>>& neutralOverlaps() const { return neutral_; }

 private:
  std::vector<int> tree_;  ///< full nbodies: root body of the tree
  std::vector<std::pair<int, int>> excluded_, neutral_;
};

}  // namespace anthrodyn
