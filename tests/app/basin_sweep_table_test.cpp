// The basin sweep's CSV (app::BasinSweepResult::table): one row per attractor and per other outcome
// at each slope, blanks where a value does not apply, fractions that add up to 1 per slope.
#include <gtest/gtest.h>

#include "saunter/app/basin_sweep_job.hpp"
#include "test_support.hpp"

namespace saunter::app {
namespace {

TEST(BasinSweepTable, CsvHasOneRowPerAttractorAndOutcome) {
  BasinSweepJobOptions o;
  o.model.model = "simplest";
  o.slope_min = 0.009;  // around Garcia's stable gait (the analysis tests' sweep)
  o.slope_max = 0.012;
  o.slope_count = 3;
  o.grid.range[0] = std::make_pair(0.17, 0.23);
  o.grid.range[1] = std::make_pair(-0.23, -0.17);
  o.grid.cells = {12};
  test::TempDir dir("saunter_sweep_table_");
  o.out = (dir.path() / "s.csv").string();
  const BasinSweepResult r = run_basin_sweep(o, RunContext{});
  r.write();
  const auto t = test::read_csv(dir.path() / "s.csv");
  EXPECT_EQ(t.header, (std::vector<std::string>{"slope", "outcome", "attractor", "branch", "period", "theta", "dtheta",
                                                "spectral_radius", "cells", "fraction"}));
  ASSERT_EQ(t.rows.size(), r.table().rows());
  EXPECT_EQ(t.text(0, "outcome"), "converged");
  EXPECT_EQ(t.text(0, "attractor"), "1");  // a whole number, as it always was
  EXPECT_EQ(t.num(0, "branch"), 1);
  double sum = 0.0;
  std::size_t first_slope_rows = 0;
  for (std::size_t i = 0; i < t.rows.size() && t.text(i, "slope") == t.text(0, "slope"); ++i, ++first_slope_rows) {
    sum += t.num(i, "fraction");
    if (t.text(i, "outcome") != "converged") {
      EXPECT_EQ(t.text(i, "attractor"), "");
      EXPECT_EQ(t.text(i, "theta"), "");
    }
  }
  EXPECT_EQ(first_slope_rows, r.slopes.front().attractors.size() + 4);
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

}  // namespace
}  // namespace saunter::app
