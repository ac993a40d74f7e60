// Contact islands of the rigid contact model (docs/contact.md "Rigid model", "Islands"): the
// connected components of the graph whose nodes are the independent groups of trees of the
// model (Data::groups: a human, or any whole subtree that hangs from the world) and whose
// edges are the contacts between two bodies. The ground is static and links nothing: a ground
// contact belongs to the island of its body's group; a segment-segment contact between two
// humans joins theirs. Contacts of different islands do not see each other's impulses, so
// G = J M^-1 J^T is block-diagonal over the islands (G_kl = 0 exactly, M is block-diagonal
// over the groups) and each block is its own contact problem (the contact graph's components,
// as in Erleben 2007).
//
// find() numbers the islands by their first contact and lists the contacts island by island,
// each island's in their original order (`slot` s holds contact order[s]): with one island the
// order is the identity. Union-find over the groups (path halving, union by index): O(groups +
// n) per step, no allocation once reserved.
#pragma once

#include <cstddef>
#include <vector>

#include "core/multibody/model.hpp"

namespace anthrodyn {

class ContactIslands {
 public:
  ContactIslands() = default;
  /// The groups of `model` (treeGroups) and the group of every body.
  explicit ContactIslands(const Model& model);
  /// Room for n contacts (allocates if more than before).
  void reserve(int n);
  int capacity() const { return static_cast<int>(order_.size()); }

  /// The islands of n contacts: contact k between bodies body_a[k] and body_b[k] (-1: the
  /// ground). Grows (allocates) if n > capacity().
  void find(const std::vector<int>& body_a, const std::vector<int>& body_b, int n);
  /// All n contacts as one island (the dense whole-scene problem, for comparisons).
  void single(int n);

  int count() const { return count_; }
  /// Island i holds the slots [start(i), start(i + 1)).
  int start(int i) const { return start_[i]; }
  int size(int i) const { return start_[i + 1] - start_[i]; }
  /// The contact in slot s.
  int contact(int s) const { return order_[s]; }
  /// The largest island's contact count (0 without contacts).
  int largest() const { return largest_; }
  /// Island i's (3 size(i))^2 block of G starts at entry offset(i) of the block buffer
  /// (column-major, leading dimension 3 size(i)); offset(count()) is the entries used.
  std::size_t offset(int i) const { return offset_[i]; }
  /// The group (Data::groups index) of a body.
  int groupOf(int body) const { return group_of_[body]; }
  int groupCount() const { return static_cast<int>(label_.size()); }

 private:
  int root(int g);
  void finish(int n);  ///< start_, order_, offset_, largest_ from island_of_
  std::vector<int> group_of_;  ///< per body
  std::vector<int> up_;        ///< per group: union-find parent
  std::vector<int> label_;     ///< per group (roots): island number, -1 none yet
  std::vector<int> island_of_, order_, start_, cursor_;
  std::vector<std::size_t> offset_;
  int count_ = 0, largest_ = 0;
};

}  // namespace anthrodyn
