// The application layer alone reproduces the CLI: basin, bifurcation and evaluate run as library
// jobs write the same files (and give the same JSON document) as the recorded CLI runs in
// tests/golden/.
#include <fstream>

#include <gtest/gtest.h>

#include "golden/golden_files.hpp"
#include "saunter/app/basin_job.hpp"
#include "saunter/app/bifurcation_job.hpp"
#include "saunter/app/evaluate_job.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

namespace fs = std::filesystem;

// Runs `job` in a fresh directory as the CLI would for golden case `name`, then compares its files
// and JSON document with the recorded ones.
template <class Job>
void expect_golden(const std::string& name, Job job) {
  const TempDir dir("app_jobs_" + name);
  const fs::path d = fs::canonical(dir.path());
  const GoldenCase c = golden_case(name);
  app::RunContext ctx;
  ctx.command_line = "saunter " + c.args;
  for (std::size_t p; (p = ctx.command_line.find("$SRC")) != std::string::npos;)
    ctx.command_line.replace(p, 4, source_dir().string());
  const auto result = job(d, ctx);
  ASSERT_TRUE(result.complete());
  result.write();
  std::ofstream(d / "stdout.txt") << result.json().dump(2) << "\n";
  const fs::path golden = golden_dir(name);
  const auto files = output_files(d);
  EXPECT_EQ(files, output_files(golden));
  for (const auto& rel : files) {
    std::ifstream in(golden / rel, std::ios::binary);
    const std::string expected((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(normalised_output(d / rel, d), expected) << name << ": " << rel.string();
  }
}

TEST(AppJobs, BasinWritesWhatTheCliWrites) {
  expect_golden("basin_direct", [](const fs::path& d, app::RunContext ctx) {
    app::BasinOptions o;
    o.init = "a";
    o.slope = 0.078;
    o.grid.cells = {12};
    o.method.follow.max_steps = 30;
    o.out = (d / "b.csv").string();
    ctx.threads = 1;
    return app::run_basin(o, ctx);
  });
}

TEST(AppJobs, BasinOnFlatGroundIsTheRecordedRunWhateverTheTerrainSeedOrPreview) {
  expect_golden("basin_direct", [](const fs::path& d, app::RunContext ctx) {
    app::BasinOptions o;
    o.init = "a";
    o.slope = 0.078;
    o.grid.cells = {12};
    o.method.follow.max_steps = 30;
    o.terrain.terrain = "flat";
    o.terrain.terrain_seed = 9;
    o.terrain.preview = "none";
    o.out = (d / "b.csv").string();
    ctx.threads = 1;
    return app::run_basin(o, ctx);
  });
}

TEST(AppJobs, BasinCellMappingsRefuseRoughGroundBeforeAnything) {
  const TempDir dir("app_jobs_basin_rough");
  for (const char* method : {"cell", "gcm"}) {
    app::BasinOptions o;
    o.init = "a";
    o.grid.cells = {4};
    o.method.method = method;
    o.terrain.terrain = "normal:sd=0.01";
    o.out = (dir.path() / "b.csv").string();
    try {
      (void)app::run_basin(o, {});
      ADD_FAILURE() << method << " took rough ground";
    } catch (const OptionError& e) {
      EXPECT_EQ(e.field(), "terrain") << e.what();
    }
    EXPECT_TRUE(fs::is_empty(dir.path())) << method;
  }
}

TEST(AppJobs, BifurcationWritesWhatTheCliWrites) {
  expect_golden("bifurcation_fixed", [](const fs::path& d, const app::RunContext& ctx) {
    app::BifurcationOptions o;
    o.model.model = "simplest";
    o.diagram.slope_min = 0.009;
    o.diagram.slope_max = 0.019;
    o.diagram.slope_count = 12;
    o.diagram.transient = 100;
    o.diagram.record = 16;
    o.out = (d / "o.csv").string();
    o.summary = (d / "s.csv").string();
    return app::run_bifurcation(o, ctx);
  });
}

TEST(AppJobs, EvaluateWritesWhatTheCliWrites) {
  expect_golden("evaluate_policy", [](const fs::path& d, const app::RunContext& ctx) {
    app::EvaluateOptions o;
    o.policy = (source_dir() / "data/policies/arc-foot-ddpg-per.json").string();
    o.set.slopes = 3;
    o.set.per_slope = 2;
    o.set.steps = 40;
    o.out = (d / "ev.csv").string();
    return app::run_evaluate(o, ctx);
  });
}

TEST(AppJobs, BadOptionsNameTheirField) {
  const TempDir dir("app_jobs_bad");
  app::BifurcationOptions o;
  o.diagram.slope_min = 0.1;
  o.diagram.slope_max = 0.05;
  o.diagram.slope_count = 3;
  o.out = (dir.path() / "o.csv").string();
  try {
    app::run_bifurcation(o, {});
    ADD_FAILURE() << "accepted an inverted slope range";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "slope_max");
    const std::string m = e.message([](const std::string& f) { return "<" + f + ">"; });
    EXPECT_EQ(m.rfind("<slope_max> 0.05", 0), 0u) << m;
    EXPECT_NE(m.find("is below <slope_min>"), std::string::npos) << m;
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));  // nothing written
}


// The slice through Table 3 state a at 0.075 lies far from the gait along dtheta2: the default
// embedding (5 cells around the slice) does not hold the attractor, and cell mapping saw none of
// its basin (0% converged, 19% "outside", where walking every start finds 19.75%). The box is
// widened to hold what the slice's starts converge to, and the two methods then agree.
TEST(AppJobs, CellMappingWidensItsBoxToHoldTheAttractorTheSliceReaches) {
  const TempDir dir("app_jobs_cell_box");
  auto basin = [&](const std::string& method) {
    app::BasinOptions o;
    o.init = "a";
    o.slope = 0.075;
    o.grid.cells = {20};
    o.method.method = method;
    o.no_png = true;
    o.out = (dir.path() / (method + ".csv")).string();
    return app::run_basin(o, {});
  };
  const app::BasinResult cell = basin("cell"), direct = basin("direct");
  ASSERT_EQ(direct.counts.total, 400);
  EXPECT_EQ(direct.counts.converged, 79);
  EXPECT_EQ(cell.counts.outside, 0);
  EXPECT_TRUE(cell.unheld.empty());
  ASSERT_EQ(cell.mapped_grid.dim(), 3);
  EXPECT_GT(cell.mapped_grid.axes[2].cells, 5);  // widened
  EXPECT_EQ(cell.mapped_grid.axes[2].cells % 2, 1);
  // Cell mapping approximates the map by cell centres: on this coarse grid 374 of 400 cells agree
  // (the rest lie on the basin boundary).
  EXPECT_NEAR(static_cast<double>(cell.counts.converged), static_cast<double>(direct.counts.converged), 8.0);
  long agree = 0;
  for (std::size_t c = 0; c < cell.map.cells.size(); ++c)
    agree += cell.map.cells[c].label == direct.map.cells[c].label;
  EXPECT_GE(agree, 360);
}

}  // namespace
}  // namespace saunter::test
