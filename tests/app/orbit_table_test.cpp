// The orbit diagram's CSVs (app::orbit_points_table, app::orbit_summary_table): what the bifurcation
// job writes is the tables' CSV, a fall is one row with blank section columns, and the summary's
// counts and settled flag are blanks where they do not apply.
#include <gtest/gtest.h>

#include "saunter/app/bifurcation_job.hpp"
#include "test_support.hpp"

namespace saunter::app {
namespace {

namespace fs = std::filesystem;

// The simplest walker continued up its cascade into the falls near 0.019 (the golden run's range).
BifurcationResult run_with_falls(const fs::path& dir) {
  BifurcationOptions o;
  o.model.model = "simplest";
  o.diagram.slope_min = 0.0145;
  o.diagram.slope_max = 0.0195;
  o.diagram.slope_count = 10;
  o.diagram.transient = 60;
  o.diagram.record = 16;
  o.diagram.chunks = 2;
  o.mode = "continue";
  o.out = (dir / "o.csv").string();
  o.summary = (dir / "s.csv").string();
  RunContext ctx;
  ctx.threads = 2;
  return run_bifurcation(o, ctx);
}

TEST(OrbitTables, TheJobWritesTheTables) {
  const test::TempDir dir("saunter_orbit_table_");
  const BifurcationResult r = run_with_falls(dir.path());
  ASSERT_TRUE(r.complete());
  r.write();
  const ResultTable points = orbit_points_table(*r.model, r.orbits), summary = orbit_summary_table(r.orbits);
  points.write_csv(dir.path() / "points.csv");
  summary.write_csv(dir.path() / "summary.csv");
  EXPECT_EQ(test::file_text(dir.path() / "o.csv"), test::file_text(dir.path() / "points.csv"));
  EXPECT_EQ(test::file_text(dir.path() / "s.csv"), test::file_text(dir.path() / "summary.csv"));

  const auto t = test::read_csv(dir.path() / "o.csv");
  EXPECT_EQ(t.header, (std::vector<std::string>{"slope", "step", "theta", "dtheta", "step_period", "status",
                                                "fall_reason"}));
  ASSERT_EQ(t.rows.size(), points.rows());
  std::size_t fell = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    if (t.text(i, "status") != "fell") {
      EXPECT_EQ(t.text(i, "fall_reason"), "");
      continue;
    }
    ++fell;
    EXPECT_EQ(t.text(i, "theta"), "");
    EXPECT_EQ(t.text(i, "dtheta"), "");
    EXPECT_NE(t.text(i, "fall_reason"), "");
    EXPECT_EQ(t.text(i, "step").find('.'), std::string::npos);  // a whole number, as it always was
  }
  EXPECT_GT(fell, 0u);

  const auto s = test::read_csv(dir.path() / "s.csv");
  EXPECT_EQ(s.header, (std::vector<std::string>{"slope", "status", "fall_reason", "fall_step", "period_estimate",
                                                "lyapunov", "mean_step_period", "distinct_points", "regime",
                                                "transient_steps", "settled", "lyapunov_error", "lyapunov_steps",
                                                "gait", "gait_spectral_radius"}));
  ASSERT_EQ(static_cast<long>(s.rows.size()), r.orbits.finished());
  for (std::size_t i = 0; i < s.rows.size(); ++i) {
    const analysis::SlopeOrbit& o = *r.orbits.slopes[i];
    EXPECT_EQ(s.text(i, "fall_step"), o.fell() ? std::to_string(o.fall_step) : "");
    EXPECT_EQ(s.text(i, "distinct_points"), o.fell() ? "" : std::to_string(o.distinct_points));
    EXPECT_EQ(s.text(i, "period_estimate"), o.period ? std::to_string(*o.period) : "");
    EXPECT_EQ(s.text(i, "settled"), !o.recorded() ? "" : o.settled ? "true" : "false");
  }
}

TEST(OrbitTables, SummaryRowsAsJsonGiveNullWhereAValueDoesNotApply) {
  analysis::OrbitDiagram d;
  analysis::SlopeOrbit fell;
  fell.slope = 0.02;
  fell.fall_reason = FallReason::hip_too_low;
  fell.fall_step = 7;
  d.slopes.emplace_back(fell);
  const nlohmann::json j = orbit_summary_table(d).row_json(0, {"slope", "status", "fall_step", "settled", "lyapunov"});
  EXPECT_EQ(j["status"], "fell");
  EXPECT_EQ(j["fall_step"], 7.0);
  EXPECT_TRUE(j["settled"].is_null());  // the walk fell before the record
  EXPECT_EQ(j["lyapunov"].dump(), "null");  // NaN
}

}  // namespace
}  // namespace saunter::app
