// Direct basin maps: the grid, attractor identity, the simplest walker's thin basin (Schwab &
// Wisse), the arc-foot walker's basin checked cell by cell, period-2 attractors, invalid starts,
// independence of the thread count, resuming, and the checkpoint and output files; on rough terrain,
// cells labelled by survival on their own slope streams.
#include "saunter/app/basin_job.hpp"
#include "saunter/analysis/basin_map.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <utility>

#include <gtest/gtest.h>

#include "saunter/util/option_error.hpp"

#include "saunter/analysis/basin_output.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/io/png_image.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/walk.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

namespace fs = std::filesystem;
using test::vec;
using test::kGarcia009;
using test::kArcGait;
using test::TempDir;

constexpr double kArcSlope = 0.078;

BasinAxis axis(int coordinate, double lo, double hi, long cells) {
  BasinAxis a;
  a.coordinate = coordinate;
  a.lo = lo;
  a.hi = hi;
  a.cells = cells;
  return a;
}

DirectBasinOptions simplest_options(long n) {
  DirectBasinOptions o;
  o.slope = 0.009;
  o.grid.base = kGarcia009;
  o.grid.axes = {axis(0, 0.1, 0.3, n), axis(1, -0.3, -0.1, n)};
  return o;
}

DirectBasinOptions arc_options(long n) {
  DirectBasinOptions o;
  o.slope = kArcSlope;
  o.grid.base = kArcGait;
  o.grid.axes = {axis(0, 0.05, 0.75, n), axis(1, -3.5, -0.5, n)};
  return o;
}

// ---- grid -------------------------------------------------------------------------------------

TEST(BasinGrid, CentresLocateBackToTheirCellsInBothModes) {
  const ModelPtr model = make_model("arc-foot");
  BasinGrid g;
  g.base = kArcGait;
  g.axes = {axis(0, 0.2, 0.6, 7), axis(2, 1.0, 2.0, 5)};
  g.validate(*model);
  EXPECT_EQ(g.cell_count(), 35);
  EXPECT_EQ(g.row_count(), 5);
  for (long c = 0; c < g.cell_count(); ++c) {
    const StateVector s = g.centre_point(c);
    EXPECT_EQ(s[1], kArcGait[1]);  // the coordinate that is not an axis stays at the base value
    EXPECT_EQ(g.locate(s), c);
  }
  EXPECT_FALSE(g.locate(vec({0.1, -1.6, 1.5})));
  EXPECT_FALSE(g.locate(vec({NAN, -1.6, 1.5})));
  EXPECT_EQ(g.axis_names(*model), (std::vector<std::string>{"theta1", "dtheta2"}));

  BasinGrid p;
  p.base = kArcGait;
  BasinAxis u, v;
  u.direction = vec({1.0, 1.0, 0.0});
  u.lo = -0.1, u.hi = 0.1, u.cells = 4;
  v.direction = vec({0.0, 0.5, 1.0});
  v.lo = -0.2, v.hi = 0.3, v.cells = 6;
  p.axes = {u, v};
  p.validate(*model);
  EXPECT_TRUE(p.direction_mode());
  for (long c = 0; c < p.cell_count(); ++c) EXPECT_EQ(p.locate(p.centre_point(c)), c);
  double t[2];
  p.coordinates(kArcGait + 0.05 * u.direction - 0.1 * v.direction, t);
  EXPECT_NEAR(t[0], 0.05, 1e-14);
  EXPECT_NEAR(t[1], -0.1, 1e-14);
  EXPECT_EQ(p.axis_names(*model), (std::vector<std::string>{"u1", "u2"}));
}

TEST(BasinGrid, BadGridsNameTheField) {
  const ModelPtr model = make_model("simplest");
  auto expect = [&](BasinGrid g, const std::string& needle) {
    try {
      g.validate(*model);
      ADD_FAILURE() << "no exception for " << needle;
    } catch (const OptionError& e) {
      EXPECT_TRUE(e.field() == needle || std::string(e.what()).find(needle) != std::string::npos) << e.what();
    }
  };
  BasinGrid ok;
  ok.base = kGarcia009;
  ok.axes = {axis(0, 0.1, 0.3, 10), axis(1, -0.3, -0.1, 10)};
  ok.validate(*model);
  BasinGrid g = ok;
  g.axes[1].hi = g.axes[1].lo;
  expect(g, "range2");
  g = ok;
  g.axes[0].cells = 0;
  expect(g, "cells");
  g = ok;
  g.axes[1].coordinate = 2;
  expect(g, "not a section coordinate");
  g = ok;
  g.axes[1].coordinate = 0;
  expect(g, "used twice");
  g = ok;
  g.axes.push_back(axis(0, 0, 1, 2));
  expect(g, "axes");
  g = ok;
  g.base = vec({0.2});
  expect(g, "base");
  g = ok;
  g.axes[0].lo = NAN;
  expect(g, "finite");
  BasinGrid d;
  d.base = kGarcia009;
  BasinAxis u;
  u.direction = vec({1.0, 2.0});
  u.lo = -1, u.hi = 1, u.cells = 3;
  BasinAxis w = u;
  w.direction = vec({-2.0, -4.0});
  d.axes = {u, w};
  expect(d, "linearly independent");
}

// ---- attractors -------------------------------------------------------------------------------

TEST(Attractors, CanonicalOrderAndMatchingByDistance) {
  Attractor a;
  a.period = 3;
  a.orbit = {vec({0.3, 1.0}), vec({0.1, 2.0}), vec({0.2, 0.0})};
  a.step_periods = {3.0, 1.0, 2.0};
  canonicalise(a);
  EXPECT_EQ(a.orbit[0], vec({0.1, 2.0}));
  EXPECT_EQ(a.orbit[1], vec({0.2, 0.0}));
  EXPECT_EQ(a.step_periods, (std::vector<double>{1.0, 2.0, 3.0}));
  Attractor b = a;
  for (auto& p : b.orbit) p[1] += 1e-9;
  std::rotate(b.orbit.begin(), b.orbit.begin() + 1, b.orbit.end());
  EXPECT_TRUE(same_attractor(a, b, 1e-8));
  EXPECT_FALSE(same_attractor(a, b, 1e-10));
  b.period = 1;
  b.orbit.resize(1);
  EXPECT_FALSE(same_attractor(a, b, 1.0));
  EXPECT_NEAR(distance_to_orbit(vec({0.2, 0.5}), a), 0.5, 1e-15);

  AttractorRegistry reg(1e-8);
  Attractor c = a;
  EXPECT_EQ(reg.add(a), 1);
  for (auto& p : c.orbit) p[0] += 1e-10;
  int called = 0;
  EXPECT_EQ(reg.add(c, [&](const Attractor&) { ++called; }), 1);  // the same attractor
  EXPECT_EQ(called, 0);
  c.orbit[0][0] += 1e-3;
  EXPECT_EQ(reg.add(c, [&](const Attractor& n) { called = n.id; }), 2);
  EXPECT_EQ(called, 2);
  EXPECT_EQ(reg.snapshot().size(), 2u);
}

// ---- the simplest walker ------------------------------------------------------------------------

TEST(DirectBasinMap, SimplestWalkerGaitCellConvergesAndItsBasinIsAThinRegion) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  // A slice centred on the gait with an odd number of cells: the gait is the centre of its cell.
  DirectBasinOptions o;
  o.slope = 0.009;
  o.grid.base = kGarcia009;
  o.grid.axes = {axis(0, kGarcia009[0] - 0.1, kGarcia009[0] + 0.1, 41), axis(1, kGarcia009[1] - 0.1, kGarcia009[1] + 0.1, 41)};
  const BasinMap m = direct_basin_map(model, {}, ctl, o);
  ASSERT_TRUE(m.complete());
  ASSERT_EQ(m.attractors.size(), 1u);
  const Attractor& a = m.attractors[0];
  EXPECT_EQ(a.period, 1);
  EXPECT_LT((a.orbit[0] - kGarcia009).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(a.spectral_radius, 0.58911, 1e-4);
  EXPECT_TRUE(a.spectral_radius < 1.0);

  const auto own = o.grid.locate(kGarcia009);
  ASSERT_TRUE(own);
  const CellOutcome& g = m.cells[static_cast<std::size_t>(*own)];
  EXPECT_EQ(g.label, CellLabel::converged);
  EXPECT_EQ(g.attractor, 1);
  EXPECT_EQ(g.steps_to_converge, 0);
  EXPECT_EQ(*own, 20 * 41 + 20);

  // Schwab & Wisse: the basin is a thin band; most of the slice falls at once.
  const BasinCounts c = count_outcomes(m);
  EXPECT_EQ(c.total, 41 * 41);
  EXPECT_GT(c.converged, 5);
  EXPECT_LT(static_cast<double>(c.converged) / static_cast<double>(c.total), 0.05);
  EXPECT_EQ(c.converged + c.fell, c.total);
  for (const CellOutcome& x : m.cells)
    if (x.label == CellLabel::fell) {
      EXPECT_GE(x.steps_to_fall, 1);
      EXPECT_NE(x.fall_reason, FallReason::none);
      EXPECT_EQ(x.steps_to_converge, -1);
      EXPECT_EQ(x.attractor, 0);
    }
}

TEST(DirectBasinMap, FindsPeriodTwoAttractors) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  DirectBasinOptions o;
  o.slope = 0.0175;  // past the first period doubling
  o.grid.base = vec({0.24, -0.24});
  o.grid.axes = {axis(0, 0.23, 0.265, 12), axis(1, -0.255, -0.225, 12)};
  o.follow.max_steps = 300;
  const BasinMap m = direct_basin_map(model, {}, ctl, o);
  ASSERT_EQ(m.attractors.size(), 1u);
  EXPECT_EQ(m.attractors[0].period, 2);
  EXPECT_NEAR(m.attractors[0].orbit[0][0], 0.2390902478725488, 1e-8);
  EXPECT_NEAR(m.attractors[0].orbit[1][0], 0.2568284905887126, 1e-8);
  EXPECT_NEAR(m.attractors[0].spectral_radius, 0.83466, 1e-4);
  EXPECT_GT(count_outcomes(m).converged, 5);
}

TEST(DirectBasinMap, StartsThatAreNotValidAreLabelledInvalid) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  DirectBasinOptions o;
  o.slope = 0.009;
  o.grid.base = kGarcia009;
  o.grid.axes = {axis(0, -0.1, 0.1, 4), axis(1, -0.3, -0.1, 3)};
  const BasinMap m = direct_basin_map(model, {}, ctl, o);
  for (long c = 0; c < o.grid.cell_count(); ++c) {
    const bool bad = o.grid.centre_point(c)[0] <= 0.0;
    EXPECT_EQ(m.cells[static_cast<std::size_t>(c)].label == CellLabel::invalid, bad) << c;
  }
  EXPECT_EQ(count_outcomes(m).invalid, 6);
}

// ---- the arc-foot walker ----------------------------------------------------------------------

TEST(DirectBasinMap, ArcFootConvergedCellsConvergeOnTheirOwnAndTheGaitIsInItsBasin) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  const DirectBasinOptions o = arc_options(24);
  const BasinMap m = direct_basin_map(model, {}, ctl, o);
  ASSERT_EQ(m.attractors.size(), 1u);
  const Attractor& a = m.attractors[0];

  StepMap map(model);
  PassiveController c2;
  const FixedPoint fp = find_fixed_point(map, kArcGait, kArcSlope, c2);
  ASSERT_TRUE(fp.converged());
  EXPECT_LT((a.orbit[0] - fp.state).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(a.spectral_radius, fp.floquet.spectral_radius, 1e-6);
  const auto own = o.grid.locate(fp.state);
  ASSERT_TRUE(own);
  EXPECT_EQ(m.cells[static_cast<std::size_t>(*own)].label, CellLabel::converged);
  EXPECT_EQ(m.cells[static_cast<std::size_t>(*own)].attractor, 1);

  // Every 5th converged cell, walked on its own for twice the step limit, ends on the gait.
  long checked = 0, seen = 0;
  for (long c = 0; c < o.grid.cell_count(); ++c) {
    const CellOutcome& x = m.cells[static_cast<std::size_t>(c)];
    if (x.label != CellLabel::converged || seen++ % 5) continue;
    WalkOptions wo;
    wo.steps = 2 * o.follow.max_steps;
    PassiveController c3;
    const WalkResult w = walk(map, o.grid.centre_point(c), kArcSlope, c3, wo);
    ASSERT_FALSE(w.fell()) << "cell " << c;
    EXPECT_LT((w.steps.back().result.section - fp.state).cwiseAbs().maxCoeff(), 1e-6) << "cell " << c;
    // And it came within the tolerance at the recorded step.
    const long k = x.steps_to_converge;
    ASSERT_GE(k, 1);
    EXPECT_LT(distance_to_orbit(w.steps[static_cast<std::size_t>(k - 1)].result.section, a), o.follow.convergence_tol);
    if (k >= 2) {
      EXPECT_GE(distance_to_orbit(w.steps[static_cast<std::size_t>(k - 2)].result.section, a), o.follow.convergence_tol);
    }
    ++checked;
  }
  EXPECT_GT(checked, 10);
  const BasinCounts n = count_outcomes(m);
  EXPECT_GT(n.converged, 40);
  EXPECT_GT(n.fell, 200);
}

// Every field of every attractor, compared with == (orbits, step periods, multipliers).
void expect_identical_attractors(const BasinMap& a, const BasinMap& b) {
  ASSERT_EQ(a.attractors.size(), b.attractors.size());
  for (std::size_t i = 0; i < a.attractors.size(); ++i) {
    const Attractor &x = a.attractors[i], &y = b.attractors[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.period, y.period);
    ASSERT_EQ(x.orbit.size(), y.orbit.size());
    for (std::size_t k = 0; k < x.orbit.size(); ++k) EXPECT_TRUE(x.orbit[k] == y.orbit[k]) << "attractor " << x.id;
    EXPECT_EQ(x.step_periods, y.step_periods);
    EXPECT_EQ(x.gait_period, y.gait_period);
    EXPECT_EQ(x.multipliers, y.multipliers);
    EXPECT_EQ(x.spectral_radius, y.spectral_radius);
  }
}

// The cell and attractor CSVs of a map, as one string.
std::string written_files(const WalkerModel& model, const BasinMap& m) {
  TempDir dir("saunter_basin_test_");
  app::basin_cells_table(model, m).write_csv(dir.path() / "b.csv");
  app::basin_attractors_table(model, m).write_csv(dir.path() / "a.csv");
  std::string text;
  for (const char* name : {"b.csv", "a.csv"}) {
    std::ifstream in(dir.path() / name, std::ios::binary);
    text.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return text;
}

TEST(DirectBasinMap, TheThreadCountDoesNotChangeTheMapBitForBit) {
  // Rows that find attractors (a period-1 gait near the middle, and others) while other rows run:
  // the attractors' orbits come from the row that finds them first in row order, whatever ran first.
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  DirectBasinOptions o = arc_options(16);
  o.threads = 1;
  const BasinMap a = direct_basin_map(model, {}, ctl, o);
  ASSERT_FALSE(a.attractors.empty());
  const std::string files = written_files(*model, a);
  for (int t : {2, 4}) {
    for (int repeat = 0; repeat < 2; ++repeat) {
      o.threads = t;
      const BasinMap b = direct_basin_map(model, {}, ctl, o);
      EXPECT_EQ(a.cells, b.cells) << "threads " << t;
      expect_identical_attractors(a, b);
      EXPECT_EQ(written_files(*model, b), files) << "threads " << t;
    }
  }
}

TEST(DirectBasinMap, AnInterruptedMapResumedEqualsTheUninterruptedOne) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  DirectBasinOptions o = arc_options(16);
  o.threads = 2;
  const BasinMap ref = direct_basin_map(model, {}, ctl, o);

  std::atomic<bool> stop{false};
  BasinPartial part;
  BasinHooks hooks;
  hooks.stop = &stop;
  hooks.on_row_done = [&](long row, const std::vector<CellOutcome>& cells) {
    part.rows.emplace_back(row, cells);
    if (part.rows.size() >= 5) stop = true;
  };
  hooks.on_attractor = [&](const Attractor& a) { part.attractors.push_back(a); };
  const BasinMap first = direct_basin_map(model, {}, ctl, o, {}, hooks);
  EXPECT_FALSE(first.complete());
  EXPECT_GE(first.finished_rows(), 5);
  EXPECT_LT(first.finished_rows(), 16);

  // Through the checkpoint files, as the CLI does.
  TempDir dir("saunter_basin_test_");
  const fs::path out = dir.path() / "basin.csv";
  const nlohmann::json params = direct_basin_parameters(*model, ctl, {}, o);
  {
    BasinCheckpoint cp(out, *model, {{"parameters", params}});
    for (const auto& a : part.attractors) cp.append_attractor(a);
    for (const auto& [row, cells] : part.rows) cp.append_row(row, cells);
  }
  const BasinPartial loaded = BasinCheckpoint::load(out, *model, o.grid, params);
  EXPECT_EQ(loaded.rows.size(), part.rows.size());
  EXPECT_EQ(loaded.attractors.size(), part.attractors.size());
  nlohmann::json other = params;
  other["slope"] = 0.07;
  EXPECT_THROW(BasinCheckpoint::load(out, *model, o.grid, other), std::invalid_argument);

  // The interrupted run kept the rows before its first unfinished one, in order.
  for (std::size_t i = 0; i < part.rows.size(); ++i) EXPECT_EQ(part.rows[i].first, static_cast<long>(i));
  for (int t : {1, 4}) {
    o.threads = t;
    const BasinMap resumed = direct_basin_map(model, {}, ctl, o, loaded);
    ASSERT_TRUE(resumed.complete());
    EXPECT_EQ(resumed.cells, ref.cells);
    expect_identical_attractors(resumed, ref);
  }
}

TEST(DirectBasinMap, BadOptionsNameTheField) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  auto expect = [&](DirectBasinOptions o, const std::string& needle) {
    try {
      direct_basin_map(model, {}, ctl, o);
      ADD_FAILURE() << "no exception for " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(needle, 0), 0u) << e.what();
    }
  };
  DirectBasinOptions o = simplest_options(4);
  o.follow.max_steps = 0;
  expect(o, "max_steps");
  o = simplest_options(4);
  o.follow.convergence_tol = 0.0;
  expect(o, "convergence_tol");
  o = simplest_options(4);
  o.follow.max_period = 0;
  expect(o, "max_period");
  o = simplest_options(4);
  o.slope = 2.0;
  expect(o, "slope");
  o = simplest_options(4);
  o.threads = -1;
  expect(o, "threads");
}

// ---- output files -----------------------------------------------------------------------------

TEST(BasinOutput, CsvAttractorTableAndImageFollowTheMap) {
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  const DirectBasinOptions o = simplest_options(20);
  const BasinMap m = direct_basin_map(model, {}, ctl, o);
  TempDir dir("saunter_basin_test_");
  app::basin_cells_table(*model, m).write_csv(dir.path() / "b.csv");
  app::basin_attractors_table(*model, m).write_csv(dir.path() / "a.csv");
  const auto t = test::read_csv(dir.path() / "b.csv");
  EXPECT_EQ(t.header, (std::vector<std::string>{"ix", "iy", "theta", "dtheta", "label", "attractor", "steps_to_converge",
                                                "steps_to_fall", "fall_reason", "probability"}));
  ASSERT_EQ(t.rows.size(), 400u);
  EXPECT_EQ(t.num(21, "ix"), 1);
  EXPECT_EQ(t.num(21, "iy"), 1);
  EXPECT_DOUBLE_EQ(t.num(21, "theta"), o.grid.centre(0, 1));
  EXPECT_DOUBLE_EQ(t.num(21, "dtheta"), o.grid.centre(1, 1));
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const CellOutcome& c = m.cells[r];
    EXPECT_EQ(t.text(r, "label"), to_string(c.label));
    EXPECT_EQ(t.text(r, "probability"), "");
    if (c.label == CellLabel::fell) {
      EXPECT_EQ(t.text(r, "attractor"), "");
      EXPECT_EQ(t.num(r, "steps_to_fall"), c.steps_to_fall);
      EXPECT_EQ(t.text(r, "fall_reason"), std::string(to_string(c.fall_reason)));
    }
  }
  const auto at = test::read_csv(dir.path() / "a.csv");
  ASSERT_EQ(at.rows.size(), 1u);
  EXPECT_EQ(at.num(0, "attractor"), 1);
  EXPECT_EQ(at.num(0, "period"), 1);
  EXPECT_NEAR(at.num(0, "theta"), kGarcia009[0], 1e-8);
  EXPECT_EQ(at.num(0, "cells"), count_outcomes(m).converged);

  const RgbImage img = basin_image(m, 3);
  EXPECT_EQ(img.width(), 60);
  EXPECT_EQ(img.height(), 60);
  // Cell (i, j) is the 3x3 block at x = 3 i, y = 3 (19 - j): axis 2 points up.
  for (long j = 0; j < 20; ++j)
    for (long i = 0; i < 20; ++i)
      EXPECT_EQ(img.at(static_cast<int>(3 * i + 1), static_cast<int>(3 * (19 - j) + 2)),
                outcome_colour(m.cells[static_cast<std::size_t>(j * 20 + i)]));
  CellOutcome conv;
  conv.label = CellLabel::converged;
  conv.attractor = 1;
  CellOutcome fell;
  fell.label = CellLabel::fell;
  fell.fall_reason = FallReason::hip_too_low;
  EXPECT_NE(outcome_colour(conv), outcome_colour(fell));
  const nlohmann::json ij = basin_image_json(*model, m, 3, "b.png");
  EXPECT_EQ(ij["axes"][0]["name"], "theta");
  EXPECT_EQ(ij["axes"][1]["lo"], -0.3);
  EXPECT_EQ(ij["width"], 60);
  EXPECT_EQ(auto_pixel(o.grid), 20);
}

}  // namespace
}  // namespace saunter::analysis

namespace saunter::analysis {
namespace {

TEST(DirectBasinMap, LanesAgreeWithTheScalarMapAndNotWithTheThreadCount) {
  // The ensemble path (FollowOptions::lanes) labels >= 99.9% of cells as the scalar path does, and
  // gives one map, bit for bit, whatever the thread count.
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  DirectBasinOptions o = arc_options(24);
  o.follow.max_steps = 30;
  o.threads = 1;
  const BasinMap scalar = direct_basin_map(model, {}, ctl, o);
  for (int lanes : allowed_lane_counts()) {
    if (lanes == 1) continue;
    o.follow.lanes = lanes;
    o.threads = 1;
    const BasinMap a = direct_basin_map(model, {}, ctl, o);
    EXPECT_GE(basin_agreement(scalar, a, 1e-6), 0.999) << "lanes " << lanes;
    EXPECT_EQ(a.attractors.size(), scalar.attractors.size()) << "lanes " << lanes;
    o.threads = 2;
    const BasinMap b = direct_basin_map(model, {}, ctl, o);
    EXPECT_EQ(a.cells, b.cells) << "lanes " << lanes;
  }
}

TEST(DirectBasinMap, LanesUnderThePolicyAgreeWithTheScalarMap) {
  // The shipped policy's closed loop (a torque per step, one controller for all lanes as for the
  // scalar walks) on lanes: the scalar map's labels and attractors, one map for any thread count.
  if (simd_lane_width() == 0) GTEST_SKIP() << "no SIMD lanes on this processor";
  const ModelPtr model = make_model("arc-foot");
  const auto ctl = make_closed_loop("policy:" + (test::source_dir() / "data/policies/arc-foot-ddpg-per.json").string(),
                                    model, {}, std::nullopt);
  DirectBasinOptions o = arc_options(16);
  o.follow.max_steps = 30;
  o.follow.lanes = 1;
  o.threads = 1;
  const BasinMap scalar = direct_basin_map(model, {}, *ctl, o);
  ASSERT_FALSE(scalar.attractors.empty());
  o.follow.lanes = 0;
  const BasinMap a = direct_basin_map(model, {}, *ctl, o);
  EXPECT_GE(basin_agreement(scalar, a, 1e-6), 0.999);
  EXPECT_EQ(a.attractors.size(), scalar.attractors.size());
  o.threads = 2;
  EXPECT_EQ(direct_basin_map(model, {}, *ctl, o).cells, a.cells);
}

TEST(DirectBasinMap, LanesAreValidated) {
  FollowOptions f;
  f.lanes = 3;
  try {
    f.validate();
    FAIL() << "lanes 3 accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "lanes");
  }
}

}  // namespace
}  // namespace saunter::analysis

// ---- rough terrain: cells labelled by survival ----------------------------------------------

namespace saunter::analysis {
namespace {

// The arc-foot map of arc_options(n) on `terrain` (not resolved), `steps` steps per cell.
DirectBasinOptions rough_options(long n, const std::string& terrain, long steps = 30) {
  DirectBasinOptions o = arc_options(n);
  o.follow.max_steps = steps;
  o.terrain.terrain = Terrain::parse(terrain);
  o.terrain.seed = 7;
  return o;
}

// Cell c as walk() labels it on TerrainStream(terrain at the map's slope, seed, c) with `ctl` as the
// walk runs it (WalkTerrain::view).
CellOutcome walked_outcome(const ModelPtr& model, const Controller& ctl, const DirectBasinOptions& o, long c) {
  const StateVector s0 = o.grid.centre_point(c);
  CellOutcome out;
  if (model->invalid_start(s0, o.slope)) {
    out.label = CellLabel::invalid;
    return out;
  }
  StepMap map(model);
  const Terrain ground = o.terrain.terrain.resolve(o.slope);
  TerrainStream slopes(ground, o.slope, o.terrain.seed, static_cast<std::uint64_t>(c));
  const auto walker = o.terrain.view(ctl.clone(), o.slope);
  WalkOptions w;
  w.steps = o.follow.max_steps;
  const WalkResult r = walk(map, s0, slopes, *walker, w);
  if (!r.fell()) {
    out.label = CellLabel::walking;
    return out;
  }
  out.label = CellLabel::fell;
  out.steps_to_fall = static_cast<int>(r.steps.size());
  out.fall_reason = r.steps.back().result.reason;
  return out;
}

// Fraction of cells of two maps with the same label.
double same_labels(const BasinMap& a, const BasinMap& b) {
  long same = 0;
  for (std::size_t c = 0; c < a.cells.size(); ++c) same += a.cells[c].label == b.cells[c].label;
  return static_cast<double>(same) / static_cast<double>(a.cells.size());
}

TEST(RoughBasinMap, EachCellIsWhatWalkGivesOnItsOwnStream) {
  // Cell c of the scalar map is walk() from its centre on TerrainStream(terrain, slope, seed, c),
  // outcome, fall step and reason, passive and under the policy with and without preview; on
  // lanes the labels agree as on flat ground (to the lanes' rounding).
  const ModelPtr model = make_model("arc-foot");
  const auto policy = make_closed_loop("policy:" + (test::source_dir() / "data/policies/arc-foot-ddpg-per.json").string(),
                                       model, {}, std::nullopt);
  PassiveController passive;
  std::vector<std::vector<CellOutcome>> policy_maps;  // with preview, without
  for (const auto& [ctl, preview] : {std::pair<const Controller*, bool>{&passive, true}, {policy.get(), true},
                                     {policy.get(), false}}) {
    DirectBasinOptions o = rough_options(16, "normal:sd=0.01", 60);
    o.terrain.preview = preview;
    o.follow.lanes = 1;
    const BasinMap scalar = direct_basin_map(model, {}, *ctl, o);
    if (ctl == policy.get()) policy_maps.push_back(scalar.cells);
    EXPECT_TRUE(scalar.attractors.empty());
    const BasinCounts n = count_outcomes(scalar);
    EXPECT_EQ(n.converged, 0);
    EXPECT_GT(n.walking, 0) << ctl->name();
    EXPECT_GT(n.fell, 0) << ctl->name();
    EXPECT_EQ(n.walking + n.fell + n.invalid, n.total);
    for (long c = 0; c < o.grid.cell_count(); ++c)
      EXPECT_EQ(scalar.cells[static_cast<std::size_t>(c)], walked_outcome(model, *ctl, o, c))
          << ctl->name() << " preview " << preview << " cell " << c;
    if (simd_lane_width() == 0) continue;
    o.follow.lanes = 0;
    EXPECT_GE(same_labels(scalar, direct_basin_map(model, {}, *ctl, o)), 0.999) << ctl->name();
  }
  // The policy's torques follow the slope it is shown: without preview some walks end otherwise.
  ASSERT_EQ(policy_maps.size(), 2u);
  EXPECT_NE(policy_maps[0], policy_maps[1]);
}

TEST(RoughBasinMap, TheMapDoesNotDependOnThreadsOrLanes) {
  // Cell c walks stream c whoever walks it: one map, bit for bit, for 1 or 2 threads, and for every
  // lane count above 1 (each lane computes alone); lanes 1, the scalar reference, agrees in labels.
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  DirectBasinOptions o = rough_options(16, "normal:sd=0.01", 40);
  o.follow.lanes = 1;
  o.threads = 1;
  const BasinMap scalar = direct_basin_map(model, {}, ctl, o);
  const std::string scalar_files = written_files(*model, scalar);
  o.threads = 2;
  EXPECT_EQ(written_files(*model, direct_basin_map(model, {}, ctl, o)), scalar_files);
  std::optional<std::string> lane_files;
  for (int lanes : allowed_lane_counts()) {
    if (lanes == 1) continue;
    o.follow.lanes = lanes;
    o.threads = 1;
    const BasinMap a = direct_basin_map(model, {}, ctl, o);
    EXPECT_GE(same_labels(scalar, a), 0.999) << "lanes " << lanes;
    o.threads = 2;
    const BasinMap b = direct_basin_map(model, {}, ctl, o);
    EXPECT_EQ(a.cells, b.cells) << "lanes " << lanes;
    if (!lane_files) lane_files = written_files(*model, a);
    EXPECT_EQ(written_files(*model, b), *lane_files) << "lanes " << lanes;
  }
}

TEST(RoughBasinMap, GroundWithoutSpreadIsTheFlatSlopeWalkedStepByStep) {
  // Every family without spread draws the slope M itself at every step: their maps are one map, bit
  // for bit (scalar and on lanes), and each cell is walk() on flat ground at M. The attractor map
  // of the flat slope chains its steps through the section (not the post-impact state) and stops at
  // convergence, so it agrees in falling or not to rounding: here on every cell.
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  TempDir dir("saunter_basin_test_");
  const fs::path profile = dir.path() / "level.csv";
  std::ofstream(profile) << "slope\n0.078\n";
  const std::string flat_profile = "file:" + profile.string();
  const long steps = 60;
  for (int lanes : {1, 0}) {
    if (lanes == 0 && simd_lane_width() == 0) continue;
    DirectBasinOptions z = rough_options(20, "normal:mean=0.078,sd=0", steps);
    z.follow.lanes = lanes;
    const BasinMap zero = direct_basin_map(model, {}, ctl, z);
    for (const std::string t : {"uniform:lo=0.078,hi=0.078", "ar1:mean=0.078,sd=0,rho=0.5", flat_profile.c_str()}) {
      DirectBasinOptions o = rough_options(20, t, steps);
      o.terrain.terrain.wrap = true;
      o.follow.lanes = lanes;
      EXPECT_EQ(direct_basin_map(model, {}, ctl, o).cells, zero.cells) << t << ", lanes " << lanes;
    }
    if (lanes != 1) continue;
    DirectBasinOptions flat_walks = z;
    flat_walks.terrain.terrain = Terrain{};
    for (long c = 0; c < z.grid.cell_count(); ++c)
      EXPECT_EQ(zero.cells[static_cast<std::size_t>(c)], walked_outcome(model, ctl, flat_walks, c)) << "cell " << c;
    DirectBasinOptions f = arc_options(20);
    f.follow.max_steps = steps;
    f.follow.lanes = 1;
    const BasinMap flat = direct_basin_map(model, {}, ctl, f);
    EXPECT_FALSE(flat.attractors.empty());
    long agree = 0;
    for (std::size_t c = 0; c < flat.cells.size(); ++c) {
      const bool fell = flat.cells[c].label == CellLabel::fell;
      agree += fell == (zero.cells[c].label == CellLabel::fell) && (!fell || flat.cells[c] == zero.cells[c]);
    }
    EXPECT_EQ(agree, static_cast<long>(flat.cells.size()));
  }
}

TEST(RoughBasinMap, AnInterruptedMapResumesAndItsCheckpointHoldsTheTerrain) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  DirectBasinOptions o = rough_options(16, "normal:sd=0.01", 40);
  o.threads = 2;
  const BasinMap ref = direct_basin_map(model, {}, ctl, o);
  std::atomic<bool> stop{false};
  BasinPartial part;
  BasinHooks hooks;
  hooks.stop = &stop;
  hooks.on_row_done = [&](long row, const std::vector<CellOutcome>& cells) {
    part.rows.emplace_back(row, cells);
    if (part.rows.size() >= 5) stop = true;
  };
  EXPECT_FALSE(direct_basin_map(model, {}, ctl, o, {}, hooks).complete());
  const nlohmann::json params = direct_basin_parameters(*model, ctl, {}, o);
  ASSERT_TRUE(params.contains("terrain"));
  EXPECT_EQ(params["terrain"]["spec"], "normal:sd=0.01");
  EXPECT_EQ(params["terrain"]["seed"], 7);
  EXPECT_EQ(params["terrain"]["preview"], "step");
  EXPECT_FALSE(direct_basin_parameters(*model, ctl, {}, arc_options(16)).contains("terrain"));  // flat: as before
  TempDir dir("saunter_basin_test_");
  const fs::path out = dir.path() / "basin.csv";
  {
    BasinCheckpoint cp(out, *model, {{"parameters", params}});
    for (const auto& [row, cells] : part.rows) cp.append_row(row, cells);
  }
  for (const std::string other : {"normal:sd=0.02", "flat"}) {
    DirectBasinOptions p = o;
    p.terrain.terrain = Terrain::parse(other);
    try {
      BasinCheckpoint::load(out, *model, o.grid, direct_basin_parameters(*model, ctl, {}, p));
      ADD_FAILURE() << "a checkpoint made on other ground was loaded: " << other;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("terrain"), std::string::npos) << e.what();
    }
  }
  DirectBasinOptions reseeded = o;
  reseeded.terrain.seed = 8;
  EXPECT_THROW(BasinCheckpoint::load(out, *model, o.grid, direct_basin_parameters(*model, ctl, {}, reseeded)),
               std::invalid_argument);
  const BasinPartial loaded = BasinCheckpoint::load(out, *model, o.grid, params);
  for (int t : {1, 2}) {
    o.threads = t;
    const BasinMap resumed = direct_basin_map(model, {}, ctl, o, loaded);
    ASSERT_TRUE(resumed.complete());
    EXPECT_EQ(resumed.cells, ref.cells) << "threads " << t;
  }
}

TEST(RoughBasinMap, AProfileShorterThanAWalkIsRefusedUnlessItWraps) {
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  TempDir dir("saunter_basin_test_");
  const fs::path profile = dir.path() / "short.csv";
  std::ofstream(profile) << "0.07\n0.08\n0.09\n";
  DirectBasinOptions o = rough_options(4, "file:" + profile.string(), 4);
  try {
    direct_basin_map(model, {}, ctl, o);
    ADD_FAILURE() << "a 3-slope profile under 4-step walks was accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "steps");
  }
  o.follow.max_steps = 3;
  EXPECT_TRUE(direct_basin_map(model, {}, ctl, o).complete());
  o.follow.max_steps = 4;
  o.terrain.terrain.wrap = true;
  EXPECT_TRUE(direct_basin_map(model, {}, ctl, o).complete());
}

}  // namespace
}  // namespace saunter::analysis
