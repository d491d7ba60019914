#include "saunter/analysis/controller_comparison.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "saunter/io/model_file.hpp"

namespace saunter::analysis {
namespace {

TEST(ControllerComparison, PassiveAgainstEnergyBestAtOneSlope) {
  const ModelPtr m = make_model("arc-foot");
  ComparisonOptions o;
  o.controllers = {"passive", "energy-best"};
  o.slope_min = o.slope_max = 0.078;
  o.slopes = 1;
  o.basin_cells = 8;
  o.basin_steps = 30;
  o.walk_steps = 60;
  const auto rows = compare_controllers(m, {}, o);
  ASSERT_EQ(rows.size(), 2u);
  const ComparisonRow& passive = rows[0];
  EXPECT_TRUE(passive.gait && passive.stable);
  EXPECT_NEAR(passive.spectral_radius, 0.319, 1e-3);  // the passive gait at 0.078 (docs/model.md)
  EXPECT_EQ(passive.gait_u_rms, 0.0);
  EXPECT_EQ(passive.walk_u_rms, 0.0);  // passive: no torque anywhere
  // Stable, but both Table 3 walks fall: the assessment says so.
  EXPECT_EQ(passive.assessment, "stable, falls from a and b");
  EXPECT_GT(passive.basin_fraction, 0.0);
  EXPECT_LE(passive.basin_fraction, 1.0);
  EXPECT_EQ(passive.outcome_a, "hip_too_low");  // the passive walker falls from Table 3 state a
  const ComparisonRow& best = rows[1];
  EXPECT_EQ(best.status, "ok");
  EXPECT_TRUE(best.stable);
  EXPECT_LE(best.spectral_radius, passive.spectral_radius + 1e-9);
  EXPECT_NE(best.resolved.find("energy:k="), std::string::npos);
  // Energy shaping does nothing on its own gait; its effort shows on the walks to it.
  EXPECT_LT(best.gait_u_rms, 1e-6);
  EXPECT_EQ(best.assessment, "stable");
  EXPECT_GT(best.walk_u_rms, 1e-4);
  EXPECT_GT(best.walk_cost_of_transport, 0.0);
  EXPECT_GT(best.walk_steps_walked, 60);
}

// A stable gait whose basin was not measured is not called unreachable.
TEST(ControllerComparison, NoBasinMeasuredIsNotAnEmptyBasin) {
  const ModelPtr m = make_model("arc-foot");
  ComparisonOptions o;
  o.controllers = {"energy-best"};
  o.slope_min = o.slope_max = 0.078;
  o.slopes = 1;
  o.basin_cells = 0;  // no basin: nothing to say the gait is reached
  o.walk_steps = 40;
  o.effort_starts = 2;
  const auto rows = compare_controllers(m, {}, o);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(rows[0].stable);
  EXPECT_TRUE(std::isnan(rows[0].basin_fraction));
  EXPECT_EQ(rows[0].assessment, "stable");  // no basin measured is not an empty basin
}

TEST(ControllerComparison, BadOptionsThrow) {
  ComparisonOptions o;
  o.controllers.clear();
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.slope_min = 0.2;
  o.slope_max = 0.1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::analysis
