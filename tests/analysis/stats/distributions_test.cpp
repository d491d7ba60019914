// The normal and Student t functions against closed forms (t with 1 and 2 degrees of freedom)
// and textbook quantiles (checked independently by numerical integration of the t density).
#include "saunter/analysis/stats/distributions.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter::analysis::stats {
namespace {

TEST(Distributions, NormalQuantilesOfTheTables) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normal_quantile(0.8), 0.8416212335729143, 1e-14);
  EXPECT_NEAR(normal_quantile(0.995), 2.5758293035489004, 1e-13);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-11);
  for (double p : {1e-6, 0.01, 0.3, 0.7, 0.99, 1 - 1e-6}) EXPECT_NEAR(normal_cdf(normal_quantile(p)), p, 1e-15 + 1e-13 * p);
  EXPECT_THROW(normal_quantile(0.0), std::invalid_argument);
  EXPECT_THROW(normal_quantile(1.0), std::invalid_argument);
}

TEST(Distributions, StudentTMatchesClosedForms) {
  for (double t : {-30.0, -2.0, -0.3, 0.0, 0.7, 4.0, 100.0}) {
    // df = 1 is the Cauchy distribution; df = 2 has F(t) = 1/2 + t / (2 sqrt(2 + t^2)).
    EXPECT_NEAR(student_t_cdf(t, 1), 0.5 + std::atan(t) / std::numbers::pi, 1e-14) << t;
    EXPECT_NEAR(student_t_cdf(t, 2), 0.5 + t / (2 * std::sqrt(2 + t * t)), 1e-14) << t;
  }
  // far tails keep their relative precision (no 1 - cdf)
  EXPECT_NEAR(student_t_two_sided(1e4, 1) / (2 * std::atan(1e-4) / std::numbers::pi), 1.0, 1e-12);
}

TEST(Distributions, StudentTQuantilesOfTheTables) {
  // two-sided 5% at 10 and 30 df, 1% at 5 df, one-sided 5% at 20 df
  EXPECT_NEAR(student_t_two_sided(2.228138851986274, 10), 0.05, 1e-12);
  EXPECT_NEAR(student_t_two_sided(2.042272456301238, 30), 0.05, 1e-12);
  EXPECT_NEAR(student_t_two_sided(4.032142983557536, 5), 0.01, 1e-12);
  EXPECT_NEAR(student_t_cdf(1.724718242920787, 20), 0.95, 1e-12);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228138851986274, 1e-10);
  EXPECT_NEAR(student_t_quantile(0.005, 5), -4.032142983557536, 1e-10);
  // large df tends to the normal
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), normal_quantile(0.975), 1e-6);
}

}  // namespace
}  // namespace saunter::analysis::stats
