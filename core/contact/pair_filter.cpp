#include "core/contact/pair_filter.hpp"

#include <algorithm>

#include "core/algorithms/kinematics.hpp"
#include "core/contact/collision.hpp"
#include "core/multibody/data.hpp"

namespace anthrodyn {

PairFilter::PairFilter(const Model& full, const ContactShapes& shapes) : tree_(full.root) {
  for (int b = 0; b < full.nbodies(); ++b)
    if (full.parent[b] >= 0) excluded_.push_back({std::min(b, full.parent[b]), std::max(b, full.parent[b])});
  // Shapes in the neutral pose, grouped by tree.
  Data data(full);
  forwardKinematics(full, data, full.neutral());
  std::vector<int> idx;
  for (int k = 0; k < static_cast<int>(shapes.shapes.size()); ++k)
    if (shapes.shapes[k].segments) idx.push_back(k);
  std::sort(idx.begin(), idx.end(), [&](int x, int y) { return tree_[shapes.shapes[x].body] < tree_[shapes.shapes[y].body]; });
  auto placed = [&](int k) {
    const ContactShape& s = shapes.shapes[k];
    const Transform& X = data.X0[s.body];
    WorldShape w;
    w.c = X.pointInverse(s.center);
    w.R = X.E.transpose() * s.axes;
    w.a = s.semi_axes;
    return w;
  };
  for (size_t i = 0; i < idx.size(); ++i) {
    const ContactShape& si = shapes.shapes[idx[i]];
    const WorldShape wi = placed(idx[i]);
    for (size_t j = i + 1; j < idx.size(); ++j) {
      const ContactShape& sj = shapes.shapes[idx[j]];
      if (tree_[sj.body] != tree_[si.body]) break;
      if (sj.body == si.body) continue;
      ContactGeometry c;
      if (shapeShapeContact(wi, placed(idx[j]), 0.0, c) && c.depth > 0.0)
        neutral_.push_back({std::min(si.body, sj.body), std::max(si.body, sj.body)});
    }
  }
  std::sort(neutral_.begin(), neutral_.end());
  neutral_.erase(std::unique(neutral_.begin(), neutral_.end()), neutral_.end());
  excluded_.insert(excluded_.end(), neutral_.begin(), neutral_.end());
  std::sort(excluded_.begin(), excluded_.end());
  excluded_.erase(std::unique(excluded_.begin(), excluded_.end()), excluded_.end());
}

bool PairFilter::excluded(int a, int b) const {
  const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
  return std::binary_search(excluded_.begin(), excluded_.end(), key);
}

}  // namespace anthrodyn
