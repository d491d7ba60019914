#include "saunter/learn/sum_tree.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace saunter::learn {
namespace {

void check_priority(std::size_t i, double p) {
  if (!(std::isfinite(p) && p >= 0.0)) {
    std::ostringstream msg;
    msg << "sum tree priority of leaf " << i << " = " << p << ": must be finite and >= 0";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace

SumTree::SumTree(std::size_t capacity) : capacity_(capacity), leaf_base_(1) {
  if (capacity == 0) throw std::invalid_argument("sum tree capacity = 0: must be >= 1");
  if (capacity > std::numeric_limits<std::size_t>::max() / 4)
    throw std::invalid_argument("sum tree capacity = " + std::to_string(capacity) + ": too large");
  while (leaf_base_ < capacity) leaf_base_ *= 2;
  sum_.assign(2 * leaf_base_, 0.0);
  max_.assign(2 * leaf_base_, 0.0);
}

void SumTree::set(std::size_t i, double p) {
  assert(i < capacity_);
  check_priority(i, p);
  std::size_t k = leaf_base_ + i;
  sum_[k] = p;
  max_[k] = p;
  for (k /= 2; k >= 1; k /= 2) {
    sum_[k] = sum_[2 * k] + sum_[2 * k + 1];
    max_[k] = std::max(max_[2 * k], max_[2 * k + 1]);
  }
}

void SumTree::assign(std::span<const double> leaves) {
  if (leaves.size() > capacity_)
    throw std::invalid_argument("sum tree assign: " + std::to_string(leaves.size()) + " leaves for capacity " +
                                std::to_string(capacity_));
  for (std::size_t i = 0; i < leaves.size(); ++i) check_priority(i, leaves[i]);
  std::fill(sum_.begin(), sum_.end(), 0.0);
  std::copy(leaves.begin(), leaves.end(), sum_.begin() + static_cast<std::ptrdiff_t>(leaf_base_));
  std::copy(sum_.begin() + static_cast<std::ptrdiff_t>(leaf_base_), sum_.end(),
            max_.begin() + static_cast<std::ptrdiff_t>(leaf_base_));
  rebuild_internal();
}

void SumTree::clear() {
  std::fill(sum_.begin(), sum_.end(), 0.0);
  std::fill(max_.begin(), max_.end(), 0.0);
}

void SumTree::rebuild_internal() {
  // The same expression per node as set(), so a bulk build equals incremental updates bit for bit.
  for (std::size_t k = leaf_base_ - 1; k >= 1; --k) {
    sum_[k] = sum_[2 * k] + sum_[2 * k + 1];
    max_[k] = std::max(max_[2 * k], max_[2 * k + 1]);
  }
}

std::size_t SumTree::find_prefix(double mass) const {
  assert(total() > 0.0 && "find_prefix on a tree with zero total");
  assert(!std::isnan(mass));
  // Past the end: walk to the last positive leaf (descending right whenever the right part has mass).
  if (mass >= total()) mass = std::numeric_limits<double>::infinity();
  if (mass < 0.0) mass = 0.0;
  std::size_t k = 1;
  while (k < leaf_base_) {
    const double left = sum_[2 * k];
    // Only ever enter a child with positive mass, so the leaf reached has positive priority even when
    // the subtraction below rounds.
    if (mass < left || !(sum_[2 * k + 1] > 0.0)) {
      k = 2 * k;
    } else {
      mass -= left;
      k = 2 * k + 1;
    }
  }
  return k - leaf_base_;
}

std::string SumTree::check_invariants() const {
  std::ostringstream msg;
  msg.precision(17);
  for (std::size_t i = 0; i < leaf_base_; ++i) {
    const double p = sum_[leaf_base_ + i];
    if (!(std::isfinite(p) && p >= 0.0)) {
      msg << "leaf " << i << " = " << p << " is not finite and >= 0";
      return msg.str();
    }
    if (i >= capacity_ && p != 0.0) {
      msg << "padding leaf " << i << " = " << p << " is not zero";
      return msg.str();
    }
    if (max_[leaf_base_ + i] != p) {
      msg << "max tree leaf " << i << " = " << max_[leaf_base_ + i] << " differs from sum tree leaf " << p;
      return msg.str();
    }
  }
  for (std::size_t k = leaf_base_ - 1; k >= 1; --k) {
    const double children = sum_[2 * k] + sum_[2 * k + 1];
    if (!(std::abs(sum_[k] - children) <= 1e-9 * std::abs(children))) {
      msg << "node " << k << " = " << sum_[k] << " but its children sum to " << children;
      return msg.str();
    }
    const double m = std::max(max_[2 * k], max_[2 * k + 1]);
    if (max_[k] != m) {
      msg << "max node " << k << " = " << max_[k] << " but its children's max is " << m;
      return msg.str();
    }
  }
  return {};
}

}  // namespace saunter::learn
