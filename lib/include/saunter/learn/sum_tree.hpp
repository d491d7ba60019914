#pragma once
/// A sum tree over a fixed number of non-negative priorities: O(log n) update and prefix search,
/// the index structure behind proportional prioritized replay.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace saunter::learn {

/// Complete binary tree stored in arrays: leaf i at position `leaf_base + i`, node k's children at 2k
/// and 2k + 1, root at 1. The leaf count is padded to a power of two with zero leaves, so that the
/// in-order position of a leaf is its index for any capacity. Every internal node is recomputed from
/// its two children on each update (never adjusted by a difference), so sums carry no drift.
/// A running maximum is kept in a second tree of the same shape.
/// Not thread-safe; the owner (ReplayBuffer) serialises access.
class SumTree {
 public:
  /// `capacity` leaves, all zero. Throws std::invalid_argument if capacity is 0.
  explicit SumTree(std::size_t capacity);

  std::size_t capacity() const { return capacity_; }

  /// Sets leaf i (i < capacity) to priority p. Throws std::invalid_argument unless p is finite and
  /// >= 0. O(log n), no allocation.
  void set(std::size_t i, double p);
  /// Leaf i's priority (i < capacity).
  double get(std::size_t i) const { return sum_[leaf_base_ + i]; }

  /// Sets all leaves at once in O(n) (leaves beyond `leaves.size()` become zero); same tree, bit for
  /// bit, as setting them one by one. Throws std::invalid_argument on a bad value or too many leaves.
  void assign(std::span<const double> leaves);
  /// All leaves zero.
  void clear();

  /// Sum of all leaves.
  double total() const { return sum_[1]; }
  /// Largest leaf (0 when all are zero). O(1).
  double max() const { return max_[1]; }

  /// The leaf i at which the cumulative sum crosses `mass`: sum_{j<i} p_j <= mass < sum_{j<=i} p_j.
  /// Never returns a zero-priority leaf. A mass at or above total() (rounding in a caller's
  /// stratification) gives the last leaf with positive priority; a negative mass counts as 0.
  /// Precondition: total() > 0 and mass is not NaN (asserted). O(log n), no allocation.
  std::size_t find_prefix(double mass) const;

  /// Empty when the tree is consistent: every internal node equals the sum of its children (relative
  /// 1e-9) and the maximum of its children, leaves are finite and >= 0, padding leaves are zero.
  /// Otherwise a description of the first violation found. O(n); for tests and debugging.
  std::string check_invariants() const;

 private:
  void rebuild_internal();

  std::size_t capacity_;
  std::size_t leaf_base_;     // number of leaves after padding to a power of two
  std::vector<double> sum_;   // 2 * leaf_base_ entries; index 0 unused
  std::vector<double> max_;   // same layout
};

}  // namespace saunter::learn
