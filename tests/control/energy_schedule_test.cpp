// The slope schedule of energy shaping: interpolation through its knots, exact derivatives, end
// values outside the grid, bad tables refused.
#include <cmath>

#include <gtest/gtest.h>

#include "saunter/control/energy_schedule.hpp"

namespace saunter {
namespace {

TEST(EnergySchedule, InterpolatesThroughItsKnotsWithAConsistentDerivative) {
  std::vector<double> s, e, k;
  for (int i = 0; i < 9; ++i) {
    s.push_back(0.02 + 0.01 * i);
    e.push_back(40.0 + 10.0 * s.back() + 30.0 * s.back() * s.back());  // smooth and increasing
    k.push_back(0.01 + 0.1 * s.back());
  }
  const EnergySchedule sch(s, e, k);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_DOUBLE_EQ(sch.reference_energy(s[i]), e[i]);
    EXPECT_DOUBLE_EQ(sch.gain(s[i]), k[i]);
  }
  const double x = 0.0537, h = 1e-6;
  EXPECT_NEAR(sch.reference_energy(x), 40.0 + 10.0 * x + 30.0 * x * x, 1e-5);
  EXPECT_NEAR(sch.reference_energy_derivative(x), (sch.reference_energy(x + h) - sch.reference_energy(x - h)) / (2 * h),
              1e-6);
  EXPECT_NEAR(sch.gain_derivative(x), (sch.gain(x + h) - sch.gain(x - h)) / (2 * h), 1e-6);
  // Outside the grid the end values hold.
  EXPECT_DOUBLE_EQ(sch.reference_energy(0.0), e.front());
  EXPECT_DOUBLE_EQ(sch.reference_energy(0.5), e.back());
  EXPECT_EQ(sch.reference_energy_derivative(0.5), 0.0);
}

TEST(EnergySchedule, BadTablesAreRefused) {
  EXPECT_THROW(EnergySchedule({0.1, 0.2, 0.3}, {1, 2, 3}), std::invalid_argument);            // too few
  EXPECT_THROW(EnergySchedule({0.1, 0.3, 0.2, 0.4}, {1, 2, 3, 4}), std::invalid_argument);    // not increasing
  EXPECT_THROW(EnergySchedule({0.1, 0.2, 0.3, 0.4}, {1, 2, NAN, 4}), std::invalid_argument);  // not finite
  EXPECT_THROW(EnergySchedule({0.1, 0.2, 0.3, 0.4}, {1, 2, 3, 4}, {1, -1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(EnergySchedule({0.1, 0.2, 0.3, 0.4}, {1, 2, 3}), std::invalid_argument);       // sizes
}

}  // namespace
}  // namespace saunter
