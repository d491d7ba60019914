// SumTree: totals, maxima and prefix search against brute force for awkward capacities, zero leaves,
// masses at and past the end, and consistency after many random updates.
#include "saunter/learn/sum_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/learn/seed_sequence.hpp"

namespace saunter::learn {
namespace {

// Smallest i whose inclusive prefix sum exceeds mass; past the end, the last positive leaf.
std::size_t brute_force_prefix(const std::vector<double>& p, double mass) {
  double c = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    c += p[i];
    if (p[i] > 0.0 && mass < c) return i;
  }
  std::size_t last = p.size();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p[i] > 0.0) last = i;
  return last;
}

TEST(SumTree, IntegerPrioritiesMatchBruteForceExactly) {
  // Small integers keep every partial sum exact, so the tree must agree with brute force exactly,
  // including masses that land on a boundary between leaves.
  Rng rng(20240611);
  for (const std::size_t capacity : {1u, 2u, 3u, 5u, 7u, 8u, 13u, 100u, 1000u}) {
    SCOPED_TRACE(capacity);
    SumTree tree(capacity);
    std::vector<double> p(capacity);
    std::uniform_int_distribution<int> value(0, 5);
    for (auto& v : p) v = value(rng) < 2 ? 0.0 : value(rng);  // about a third zeros
    p[capacity / 2] = 3.0;                                      // at least one positive leaf
    for (std::size_t i = 0; i < capacity; ++i) tree.set(i, p[i]);
    const double total = std::accumulate(p.begin(), p.end(), 0.0);
    EXPECT_EQ(tree.total(), total);
    EXPECT_EQ(tree.max(), *std::max_element(p.begin(), p.end()));
    for (std::size_t i = 0; i < capacity; ++i) EXPECT_EQ(tree.get(i), p[i]);

    std::vector<double> masses = {0.0, -1.0, total, total + 0.5, 2 * total,
                                  std::nextafter(total, 0.0), std::numeric_limits<double>::infinity()};
    for (double m = 0.0; m <= total; m += 1.0) masses.push_back(m);  // every leaf boundary
    std::uniform_real_distribution<double> u(0.0, total);
    for (int k = 0; k < 500; ++k) masses.push_back(u(rng));
    for (const double m : masses) {
      const std::size_t got = tree.find_prefix(m);
      ASSERT_EQ(got, brute_force_prefix(p, std::max(m, 0.0))) << "mass " << m;
      ASSERT_GT(p[got], 0.0);
    }
    EXPECT_EQ(tree.check_invariants(), "");
  }
}

TEST(SumTree, RealPrioritiesCrossTheMassAndSkipZeros) {
  Rng rng(7);
  for (const std::size_t capacity : {6u, 31u, 129u}) {
    SCOPED_TRACE(capacity);
    SumTree tree(capacity);
    std::vector<double> p(capacity);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (auto& v : p) v = u01(rng) < 0.3 ? 0.0 : std::exp(6.0 * u01(rng) - 3.0);
    p[0] = 0.0;             // a zero at each end
    p[capacity - 1] = 0.0;
    p[1] = 1e-12;           // and a tiny positive next to it
    p[capacity - 2] = 0.7;
    for (std::size_t i = 0; i < capacity; ++i) tree.set(i, p[i]);
    std::vector<double> cum(capacity);
    std::partial_sum(p.begin(), p.end(), cum.begin());
    EXPECT_NEAR(tree.total(), cum.back(), 1e-12 * cum.back());
    for (int k = 0; k < 2000; ++k) {
      const double m = u01(rng) * tree.total();
      const std::size_t i = tree.find_prefix(m);
      ASSERT_LT(i, capacity);
      ASSERT_GT(p[i], 0.0);
      const double before = i == 0 ? 0.0 : cum[i - 1];
      const double tol = 1e-12 * cum.back();
      ASSERT_LE(before, m + tol);
      ASSERT_GT(cum[i], m - tol);
    }
    // Past the end: the last positive leaf, never the zero padding or the trailing zero leaf.
    EXPECT_EQ(tree.find_prefix(tree.total()), capacity - 2);
    EXPECT_EQ(tree.find_prefix(1e300), capacity - 2);
  }
}

TEST(SumTree, MassPastTheEndGivesLastPositiveLeaf) {
  SumTree tree(5);
  tree.set(0, 1.0);
  tree.set(1, 2.0);
  EXPECT_EQ(tree.find_prefix(2.999), 1u);
  EXPECT_EQ(tree.find_prefix(3.0), 1u);
  EXPECT_EQ(tree.find_prefix(4.0), 1u);
  EXPECT_EQ(tree.find_prefix(0.0), 0u);
  EXPECT_EQ(tree.find_prefix(-5.0), 0u);
  tree.set(0, 0.0);
  EXPECT_EQ(tree.find_prefix(0.0), 1u);  // a zero leaf is never returned, not even at mass 0
  tree.set(4, 0.5);
  EXPECT_EQ(tree.find_prefix(2.0), 4u);
  EXPECT_EQ(tree.find_prefix(1.999), 1u);
}

TEST(SumTree, InvariantsHoldAfterManyRandomUpdates) {
  Rng rng(99);
  for (const std::size_t capacity : {1u, 37u, 64u, 1000u}) {
    SCOPED_TRACE(capacity);
    SumTree tree(capacity);
    std::vector<double> p(capacity, 0.0);
    std::uniform_int_distribution<std::size_t> index(0, capacity - 1);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int k = 0; k < 20000; ++k) {
      const std::size_t i = index(rng);
      p[i] = u01(rng) < 0.2 ? 0.0 : 10.0 * u01(rng);
      tree.set(i, p[i]);
      if (k % 1000 == 999) {
        ASSERT_EQ(tree.check_invariants(), "");
        ASSERT_EQ(tree.max(), *std::max_element(p.begin(), p.end()));
        const double total = std::accumulate(p.begin(), p.end(), 0.0);
        ASSERT_NEAR(tree.total(), total, 1e-12 * capacity * std::max(total, 1.0));
      }
    }
    // The max follows decreases too (not a running maximum).
    for (std::size_t i = 0; i < capacity; ++i) tree.set(i, 0.25);
    EXPECT_EQ(tree.max(), 0.25);
    EXPECT_EQ(tree.check_invariants(), "");
  }
}

TEST(SumTree, BulkAssignEqualsIncrementalUpdatesBitForBit) {
  Rng rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<double> p(77);
  for (auto& v : p) v = u01(rng) * u01(rng);
  SumTree one_by_one(100), bulk(100);
  for (std::size_t i = 0; i < p.size(); ++i) one_by_one.set(i, p[i]);
  bulk.set(90, 5.0);  // overwritten by assign
  bulk.assign(p);
  EXPECT_EQ(bulk.total(), one_by_one.total());
  EXPECT_EQ(bulk.max(), one_by_one.max());
  EXPECT_EQ(bulk.get(90), 0.0);
  for (int k = 0; k < 1000; ++k) {
    const double m = u01(rng) * bulk.total();
    ASSERT_EQ(bulk.find_prefix(m), one_by_one.find_prefix(m));
  }
  EXPECT_EQ(bulk.check_invariants(), "");
  bulk.clear();
  EXPECT_EQ(bulk.total(), 0.0);
  EXPECT_EQ(bulk.max(), 0.0);
}

TEST(SumTree, RejectsBadCapacityAndPriorities) {
  EXPECT_THROW(SumTree(0), std::invalid_argument);
  SumTree tree(3);
  EXPECT_THROW(tree.set(1, -1.0), std::invalid_argument);
  EXPECT_THROW(tree.set(1, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(tree.set(1, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(tree.assign(std::vector<double>(4, 1.0)), std::invalid_argument);
  EXPECT_THROW(tree.assign(std::vector<double>{1.0, -2.0}), std::invalid_argument);
  EXPECT_EQ(tree.total(), 0.0);  // the rejected calls changed nothing
  EXPECT_EQ(tree.check_invariants(), "");
}

}  // namespace
}  // namespace saunter::learn
