#include "saunter/analysis/walk_summary.hpp"

#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

TEST(WalkSummary, ConvergedGaitAndFall) {
  auto m = make_model("simplest");
  StepMap map(m);
  PassiveController ctl;
  WalkOptions w;
  w.steps = 60;
  // Near the stable long-period gait: converges (multipliers ~0.59 in modulus).
  const StateVector s0 = test::vec({0.2003109 + 1e-4, -0.1998325});
  const auto walked = walk(map, s0, 0.009, ctl, w);
  const auto sum = analysis::summarize_walk(walked, s0, {1e-8});
  EXPECT_FALSE(sum.fell);
  EXPECT_EQ(sum.steps_walked, 60);
  ASSERT_TRUE(sum.converged_at.has_value());
  EXPECT_GT(*sum.converged_at, 5);
  EXPECT_LT(*sum.converged_at, 60);
  EXPECT_LT(sum.final_step_change, 1e-8);
  EXPECT_NEAR(sum.mean_step_period, 3.88, 0.05);
  // Near the unstable short-period gait: the perturbation grows (multiplier ~4) until it falls.
  const StateVector s1 = test::vec({0.19393736960624 + 1e-3, -0.20386692731962});
  const auto fell = walk(map, s1, 0.009, ctl, w);
  const auto sf = analysis::summarize_walk(fell, s1);
  EXPECT_TRUE(sf.fell || !sf.converged_at.has_value());
}

}  // namespace
}  // namespace saunter
