#include "core/contact/islands.hpp"

#include <algorithm>

namespace anthrodyn {

ContactIslands::ContactIslands(const Model& model) : group_of_(bodyGroups(model)), start_(1, 0), offset_(1, 0) {
  const int ng = static_cast<int>(treeGroups(model).size()) - 1;
  up_.assign(ng, 0);
  label_.assign(ng, -1);
}

void ContactIslands::reserve(int n) {
  if (n <= capacity()) return;
  island_of_.resize(n);
  order_.resize(n);
  cursor_.resize(n);
  start_.resize(n + 1);
  offset_.resize(n + 1);
}

int ContactIslands::root(int g) {
  while (up_[g] != g) g = up_[g] = up_[up_[g]];  // path halving
  return g;
}

void ContactIslands::find(const std::vector<int>& body_a, const std::vector<int>& body_b, int n) {
  if (n > capacity()) reserve(std::max(n, 2 * capacity()));
  const int ng = groupCount();
  for (int g = 0; g < ng; ++g) up_[g] = g, label_[g] = -1;
  for (int k = 0; k < n; ++k) {  // a body-body contact joins the two groups (the ground: nothing)
    if (body_b[k] < 0) continue;
    const int a = root(group_of_[body_a[k]]), b = root(group_of_[body_b[k]]);
    if (a != b) up_[std::max(a, b)] = std::min(a, b);
  }
  count_ = 0;
  for (int k = 0; k < n; ++k) {  // islands numbered by their first contact
    int& l = label_[root(group_of_[body_a[k]])];
    if (l < 0) l = count_++;
    island_of_[k] = l;
  }
  finish(n);
}

void ContactIslands::single(int n) {
  if (n > capacity()) reserve(std::max(n, 2 * capacity()));
  count_ = n > 0 ? 1 : 0;
  for (int k = 0; k < n; ++k) island_of_[k] = 0;
  finish(n);
}

void ContactIslands::finish(int n) {
  // counting sort by island, stable: each island's contacts keep their order
  for (int i = 0; i <= count_; ++i) start_[i] = 0;
  for (int k = 0; k < n; ++k) ++start_[island_of_[k] + 1];
  largest_ = 0;
  offset_[0] = 0;
  for (int i = 0; i < count_; ++i) {
    const std::size_t m = static_cast<std::size_t>(start_[i + 1]);
    largest_ = std::max(largest_, start_[i + 1]);
    offset_[i + 1] = offset_[i] + 9 * m * m;
    start_[i + 1] += start_[i];
    cursor_[i] = start_[i];
  }
  for (int k = 0; k < n; ++k) order_[cursor_[island_of_[k]]++] = k;
}

}  // namespace anthrodyn
