// Basin size over slope: fractions, branches across slopes, the CSV, and resuming a sweep.
#include "saunter/analysis/basin_sweep.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <optional>

#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

namespace fs = std::filesystem;
using test::vec;
using test::TempDir;

BasinSweepOptions simplest_sweep(BasinMethod m) {
  BasinSweepOptions o;
  o.grid.base = vec({0.2, -0.2});
  BasinAxis a, b;
  a.coordinate = 0, a.lo = 0.17, a.hi = 0.23, a.cells = 20;
  b.coordinate = 1, b.lo = -0.23, b.hi = -0.17, b.cells = 20;
  o.grid.axes = {a, b};
  o.slope_min = 0.009;
  o.slope_max = 0.012;
  o.slope_count = 3;
  o.method = m;
  return o;
}

void expect_same(const std::vector<SlopeBasins>& a, const std::vector<SlopeBasins>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].index, b[i].index);
    EXPECT_EQ(a[i].slope, b[i].slope);
    EXPECT_EQ(a[i].fell, b[i].fell);
    EXPECT_EQ(a[i].walking, b[i].walking);
    EXPECT_EQ(a[i].total, b[i].total);
    ASSERT_EQ(a[i].attractors.size(), b[i].attractors.size());
    for (std::size_t j = 0; j < a[i].attractors.size(); ++j) {
      EXPECT_EQ(a[i].attractors[j].cells, b[i].attractors[j].cells);
      EXPECT_EQ(a[i].attractors[j].branch, b[i].attractors[j].branch);
      EXPECT_TRUE(same_attractor(a[i].attractors[j].attractor, b[i].attractors[j].attractor, 1e-9));
    }
  }
}

TEST(BasinSweep, FractionsPerSlopeSumToOneAndTheGaitIsOneBranch) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  for (BasinMethod m : {BasinMethod::direct, BasinMethod::cell}) {
    const auto slopes = basin_sweep(model, {}, ctl, simplest_sweep(m));
    ASSERT_EQ(slopes.size(), 3u) << to_string(m);
    for (const SlopeBasins& s : slopes) {
      long sum = s.walking + s.fell + s.invalid + s.outside;
      for (const auto& a : s.attractors) sum += a.cells;
      EXPECT_EQ(sum, s.total);
      EXPECT_EQ(s.total, 400);
      ASSERT_EQ(s.attractors.size(), 1u) << to_string(m) << " slope " << s.slope;
      EXPECT_EQ(s.attractors[0].attractor.period, 1);
      EXPECT_EQ(s.attractors[0].branch, 1);
      EXPECT_GT(s.attractors[0].cells, 0);
    }
    EXPECT_DOUBLE_EQ(slopes[1].slope, 0.0105);
    // The period-1 gait moves with the slope (theta grows).
    EXPECT_LT(slopes[0].attractors[0].attractor.orbit[0][0], slopes[2].attractors[0].attractor.orbit[0][0]);
  }
}

TEST(BasinSweep, BranchesJoinNearbyOrbitsOfOnePeriod) {
  auto att = [](int id, int period, double x) {
    SweepAttractor s;
    s.attractor.id = id;
    s.attractor.period = period;
    for (int p = 0; p < period; ++p) s.attractor.orbit.push_back(vec({x + 0.001 * p, -x}));
    return s;
  };
  std::vector<SlopeBasins> v(3);
  v[0].attractors = {att(1, 1, 0.20), att(2, 2, 0.30)};
  v[1].attractors = {att(1, 1, 0.21), att(2, 1, 0.50)};
  v[2].attractors = {att(1, 2, 0.31), att(2, 1, 0.22)};
  join_branches(v, 0.05);
  EXPECT_EQ(v[0].attractors[0].branch, 1);
  EXPECT_EQ(v[0].attractors[1].branch, 2);
  EXPECT_EQ(v[1].attractors[0].branch, 1);
  EXPECT_EQ(v[1].attractors[1].branch, 3);  // far from every orbit of the previous slope
  EXPECT_EQ(v[2].attractors[0].branch, 4);  // period 2 again, but the period-2 branch broke off
  EXPECT_EQ(v[2].attractors[1].branch, 1);
}

TEST(BasinSweep, BranchesFollowTheContinuationWhereOrbitsMoveFar) {
  auto att = [](double x) {
    SweepAttractor s;
    s.attractor.id = 1;
    s.attractor.period = 1;
    s.attractor.orbit = {vec({x, -x})};
    return s;
  };
  std::vector<SlopeBasins> v(3);
  v[0].slope = 0.01, v[1].slope = 0.02, v[2].slope = 0.03;
  v[0].attractors = {att(0.2)};
  v[1].attractors = {att(0.5)};
  v[2].attractors = {att(0.8)};
  int calls = 0;
  join_branches(v, 0.05, [&](const Attractor& a, double from, double to) -> std::optional<Attractor> {
    ++calls;
    EXPECT_LT(from, to);
    if (to > 0.025) return std::nullopt;  // the continuation to the last slope fails
    Attractor b = a;
    b.orbit[0] = vec({0.5, -0.5});
    return b;
  });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(v[0].attractors[0].branch, 1);
  EXPECT_EQ(v[1].attractors[0].branch, 1);  // 0.3 apart, but Newton from the first lands on it
  EXPECT_EQ(v[2].attractors[0].branch, 2);
}

// Slopes run side by side, each map on one thread, or one slope's map on all of them: the same
// sweep either way, for every method.
TEST(BasinSweep, TheThreadCountChangesNothing) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  for (BasinMethod m : {BasinMethod::direct, BasinMethod::cell}) {
    BasinSweepOptions o = simplest_sweep(m);
    o.threads = 1;
    const auto one = basin_sweep(model, {}, ctl, o);
    o.threads = 3;
    const auto three = basin_sweep(model, {}, ctl, o);
    SCOPED_TRACE(to_string(m));
    expect_same(three, one);
  }
}

TEST(BasinSweep, AnInterruptedSweepResumesFromItsCheckpoint) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  const BasinSweepOptions o = simplest_sweep(BasinMethod::direct);
  const auto ref = basin_sweep(model, {}, ctl, o);

  TempDir dir("saunter_sweep_test_");
  const fs::path out = dir.path() / "sweep.csv";
  const nlohmann::json params = basin_sweep_parameters(*model, ctl, {}, o);
  std::atomic<bool> stop{false};
  std::size_t first = 0;
  {
    BasinSweepCheckpoint cp(out, *model, {{"parameters", params}});
    BasinSweepHooks hooks;
    hooks.stop = &stop;
    hooks.on_slope_done = [&](const SlopeBasins& s) {
      cp.append(s);
      stop = true;
    };
    // Slopes run side by side: the one running beside the first may finish before it sees the flag.
    first = basin_sweep(model, {}, ctl, o, {}, hooks).size();
    EXPECT_GE(first, 1u);
    EXPECT_LT(first, 3u);
  }
  auto loaded = BasinSweepCheckpoint::load(out, *model, o, params);
  ASSERT_EQ(loaded.size(), first);
  const auto resumed = basin_sweep(model, {}, ctl, o, std::move(loaded));
  expect_same(resumed, ref);
  BasinSweepCheckpoint::remove(out, *model);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(BasinSweep, BadOptionsNameTheField) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  BasinSweepOptions o = simplest_sweep(BasinMethod::cell);
  o.slope_max = 0.001;
  try {
    basin_sweep(model, {}, ctl, o);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("slope_max", 0), 0u) << e.what();
  }
  o = simplest_sweep(BasinMethod::cell);
  o.slope_count = 0;
  EXPECT_THROW(basin_sweep(model, {}, ctl, o), std::invalid_argument);
  EXPECT_THROW(parse_basin_method("monte-carlo"), std::invalid_argument);
  EXPECT_EQ(parse_basin_method("gcm"), BasinMethod::gcm);
}

}  // namespace
}  // namespace saunter::analysis
