#include "saunter/analysis/fixed_point.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

using test::vec;

TEST(FixedPoint, NewtonFindsGarciasGaitsFromNearbyGuesses) {
  const auto ref = test::read_csv(test::source_dir() / "tests/data/simplest_walker_garcia1998.csv");
  StepMap map(make_model("simplest"));
  PassiveController ctl;
  for (std::size_t i = 0; i < ref.rows.size(); ++i) {
    const StateVector exact = vec({ref.num(i, "theta"), ref.num(i, "theta_dot")});
    const FixedPoint fp = find_fixed_point(map, exact + vec({2e-3, -1e-3}), ref.num(i, "gamma"), ctl);
    ASSERT_TRUE(fp.converged()) << fp.message;
    EXPECT_LT((fp.state - exact).cwiseAbs().maxCoeff(), 1e-9) << ref.text(i, "gait");
    EXPECT_NEAR(fp.gait_period, ref.num(i, "step_time"), 1e-8);
    EXPECT_LT(fp.iterations, 10);
    const std::complex<double> mu = fp.floquet.multipliers[0];
    if (ref.text(i, "gait") == "long_period_stable") {
      EXPECT_TRUE(fp.floquet.stable);
      EXPECT_EQ(fp.floquet.dominant, MultiplierKind::torus);
      EXPECT_NEAR(mu.real(), ref.num(i, "eig1_re"), ref.num(i, "eig_tolerance"));
      EXPECT_NEAR(std::abs(mu.imag()), ref.num(i, "eig1_im"), ref.num(i, "eig_tolerance"));
    } else {
      EXPECT_FALSE(fp.floquet.stable);
      EXPECT_EQ(fp.floquet.dominant, MultiplierKind::fold);
      EXPECT_NEAR(mu.real(), ref.num(i, "eig1_re"), ref.num(i, "eig_tolerance"));
      EXPECT_NEAR(fp.floquet.multipliers[1].real(), ref.num(i, "eig2_re"), ref.num(i, "eig_tolerance"));
    }
  }
}

TEST(FixedPoint, SearchWithoutGuessFindsBothSimplestWalkerGaits) {
  StepMap map(make_model("simplest"));
  PassiveController ctl;
  SearchOptions so;
  so.seed = 7;
  const auto found = search_fixed_points(map, 0.009, ctl, so);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_NEAR(found[0].state[0], 0.20031090049483, 1e-9);  // stable first
  EXPECT_TRUE(found[0].floquet.stable);
  EXPECT_NEAR(found[1].state[0], 0.19393736960624, 1e-9);
  EXPECT_FALSE(found[1].floquet.stable);
}

TEST(FixedPoint, RimlessWheelMatchesTheAnalyticGait) {
  auto m = std::make_shared<RimlessWheel>(RimlessWheelParameters{});
  StepMap map(m);
  PassiveController ctl;
  const FixedPoint fp = find_fixed_point(map, vec({1.0}), 0.1, ctl);
  ASSERT_TRUE(fp.converged()) << fp.message;
  EXPECT_NEAR(fp.state[0], m->analytic_omega(0.1), 1e-10);
  EXPECT_NEAR(fp.floquet.multipliers[0].real(), m->analytic_multiplier(), 1e-10);
}

TEST(FixedPoint, ArcFootGaitAndPeriodTwoOfThePeriodOneGait) {
  StepMap map(make_model("arc-foot"));
  PassiveController ctl;
  const StateVector gait = vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});
  const FixedPoint fp = find_fixed_point(map, gait + vec({0.01, 0.05, -0.05}), 0.078, ctl);
  ASSERT_TRUE(fp.converged()) << fp.message;
  EXPECT_LT((fp.state - gait).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_TRUE(fp.floquet.stable);
  NewtonOptions two;
  two.period = 2;
  const FixedPoint fp2 = find_fixed_point(map, gait, 0.078, ctl, two);
  ASSERT_TRUE(fp2.converged());
  EXPECT_EQ(minimal_period(fp2, 1e-8), 1);
  EXPECT_NEAR(fp2.gait_period, 2 * fp.gait_period, 1e-9);
}

TEST(FixedPoint, FailuresAreStatusesAndBadInputThrows) {
  StepMap map(make_model("simplest"));
  PassiveController ctl;
  const FixedPoint fell = find_fixed_point(map, vec({0.2, -0.01}), 0.009, ctl);
  EXPECT_EQ(fell.status, FixedPointStatus::fell);
  EXPECT_FALSE(fell.message.empty());
  EXPECT_THROW(find_fixed_point(map, vec({0.2, -0.2, 0.1}), 0.009, ctl), std::invalid_argument);
  NewtonOptions bad;
  bad.period = 0;
  EXPECT_THROW(find_fixed_point(map, vec({0.2, -0.2}), 0.009, ctl, bad), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::analysis
