// Performance profiles: the fraction above each threshold counted by hand (strata weighted
// equally), and bands that hold the estimate and shrink to it where every resample agrees.
#include "saunter/analysis/stats/performance_profile.hpp"

#include <gtest/gtest.h>

namespace saunter::analysis::stats {
namespace {

TEST(PerformanceProfile, FractionAboveEachThreshold) {
  const StratifiedSample s{{0.1, 0.5, 0.5, 0.9}};
  const auto f = fraction_above(s, {0.0, 0.1, 0.5, 0.8, 1.0});
  ASSERT_EQ(f.size(), 5u);
  EXPECT_DOUBLE_EQ(f[0], 1.0);
  EXPECT_DOUBLE_EQ(f[1], 0.75);  // strictly above: 0.1 itself does not count
  EXPECT_DOUBLE_EQ(f[2], 0.25);
  EXPECT_DOUBLE_EQ(f[3], 0.25);
  EXPECT_DOUBLE_EQ(f[4], 0.0);
  // two strata of different sizes weigh the same: (1/2 + 1/4) / 2
  EXPECT_DOUBLE_EQ(fraction_above({{0, 1}, {0, 0, 0, 1}}, {0.5})[0], 0.375);
}

TEST(PerformanceProfile, BandsHoldTheEstimate) {
  BootstrapOptions o;
  o.resamples = 2000;
  const StratifiedSample s{{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}};
  const auto p = performance_profile(s, {-1.0, 0.45, 2.0}, o);
  ASSERT_EQ(p.fraction.size(), 3u);
  EXPECT_EQ(p.fraction[0].lo, 1.0);  // every resample is above -1
  EXPECT_EQ(p.fraction[0].hi, 1.0);
  EXPECT_DOUBLE_EQ(p.fraction[1].estimate, 0.6);
  EXPECT_LT(p.fraction[1].lo, 0.6);
  EXPECT_GT(p.fraction[1].hi, 0.6);
  EXPECT_EQ(p.fraction[2].hi, 0.0);
}

}  // namespace
}  // namespace saunter::analysis::stats
