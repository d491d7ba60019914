#include "saunter/analysis/controller_comparison.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "saunter/analysis/comparison_checkpoint.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::analysis {
namespace {

std::string test_slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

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

// A small grid of the simplest walker: slopes where its gait is stable, and beyond.
ComparisonOptions small_grid() {
  ComparisonOptions o;
  o.controllers = {"passive"};
  o.slope_min = 0.005;
  o.slope_max = 0.018;
  o.slopes = 6;
  o.basin_cells = 8;
  o.basin_steps = 30;
  o.walk_steps = 40;
  o.effort_starts = 2;
  return o;
}

void expect_same_rows(const std::vector<ComparisonRow>& a, const std::vector<ComparisonRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    EXPECT_EQ(a[i].controller, b[i].controller);
    EXPECT_EQ(a[i].slope, b[i].slope);
    EXPECT_EQ(a[i].assessment, b[i].assessment);
    // Bit for bit: NaN fields compare equal by their bits.
    for (auto f : {&ComparisonRow::spectral_radius, &ComparisonRow::basin_fraction, &ComparisonRow::gait_period,
                   &ComparisonRow::walk_u_rms, &ComparisonRow::step_length})
      EXPECT_EQ(std::isnan(a[i].*f) ? 0.0 : a[i].*f, std::isnan(b[i].*f) ? 0.0 : b[i].*f);
    EXPECT_EQ(a[i].gait_state, b[i].gait_state);
    EXPECT_EQ(a[i].steps_a, b[i].steps_a);
    EXPECT_EQ(a[i].walk_steps_walked, b[i].walk_steps_walked);
  }
}

// Slopes run in parallel, and each slope's rows depend on nothing else: any thread count gives
// the same rows, in grid order.
TEST(ControllerComparison, TheThreadCountChangesNoRow) {
  const ModelPtr m = make_model("simplest");
  ComparisonOptions o = small_grid();
  o.threads = 1;
  const auto one = compare_controllers(m, {}, o);
  o.threads = 3;
  const auto three = compare_controllers(m, {}, o);
  ASSERT_EQ(one.size(), 6u);
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i].slope, comparison_slope(o, static_cast<int>(i)));
  expect_same_rows(one, three);
}

// A stopped comparison keeps the slopes that ran; given them back, it does only the others and
// ends with the rows of a run that never stopped.
TEST(ControllerComparison, AStoppedRunGoesOnFromItsFinishedSlopes) {
  const ModelPtr m = make_model("simplest");
  ComparisonOptions o = small_grid();
  o.threads = 1;
  const auto all = compare_controllers(m, {}, o);

  std::atomic<bool> stop{false};
  ComparisonHooks hooks;
  hooks.stop = &stop;
  std::vector<SlopeComparison> kept;
  hooks.on_slope_done = [&](const SlopeComparison& s) {
    kept.push_back(s);
    if (kept.size() == 2) stop = true;
  };
  const auto part = compare_controllers(m, {}, o, {}, hooks);
  ASSERT_EQ(part.size(), 2u);
  EXPECT_EQ(part[0].index, 0);
  EXPECT_EQ(part[1].index, 1);

  long ran = 0;
  ComparisonHooks again;
  again.on_slope_done = [&](const SlopeComparison&) { ++ran; };
  const auto rest = compare_controllers(m, {}, o, kept, again);
  EXPECT_EQ(ran, 4);
  std::vector<ComparisonRow> rows;
  for (const auto& s : rest)
    for (const auto& r : s.rows) rows.push_back(r);
  expect_same_rows(all, rows);

  std::vector<SlopeComparison> twice{kept[0], kept[0]};
  EXPECT_THROW(compare_controllers(m, {}, o, twice, again), std::invalid_argument);
}

TEST(ComparisonCheckpoint, KeepsTheFinishedSlopesBitForBitAndRefusesAnotherRunsOrADamagedFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("saunter_cmp_ckpt_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto out = dir / "c.csv";
  const ModelPtr m = make_model("simplest");
  ComparisonOptions o = small_grid();
  o.slopes = 3;
  const auto params = comparison_parameters(*m, {}, o);
  const auto slopes = compare_controllers(m, {}, o, {}, {});
  ASSERT_EQ(slopes.size(), 3u);
  {
    ComparisonCheckpoint c(out, {{"parameters", params}}, {});
    EXPECT_FALSE(ComparisonCheckpoint::exists(out));  // nothing written before a slope finishes
    c.append(slopes[2]);
    c.append(slopes[0]);
  }
  ASSERT_TRUE(ComparisonCheckpoint::exists(out));
  const auto back = ComparisonCheckpoint::load(out, o, params);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].index, 2);
  EXPECT_EQ(back[1].index, 0);
  expect_same_rows(back[0].rows, slopes[2].rows);
  expect_same_rows(back[1].rows, slopes[0].rows);

  // Other options: refused, naming the option.
  ComparisonOptions other = o;
  other.walk_steps = 41;
  try {
    ComparisonCheckpoint::load(out, other, comparison_parameters(*m, {}, other));
    ADD_FAILURE() << "another run's checkpoint was loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("walk_steps"), std::string::npos) << e.what();
  }
  // Every damaged byte and every truncation: refused with one line naming the file.
  const std::string good = test_slurp(ComparisonCheckpoint::path(out));
  for (std::size_t i = 0; i < good.size(); i += 7) {
    for (int cut = 0; cut < 2; ++cut) {
      std::string bad = cut ? good.substr(0, i) : good;
      if (!cut) bad[i] = static_cast<char>(bad[i] ^ 0x20);
      std::ofstream(ComparisonCheckpoint::path(out), std::ios::binary) << bad;
      try {
        ComparisonCheckpoint::load(out, o, params);
        ADD_FAILURE() << (cut ? "a truncation at " : "a flipped byte at ") << i << " was accepted";
      } catch (const std::invalid_argument& e) {
        const std::string w = e.what();
        EXPECT_NE(w.find(ComparisonCheckpoint::path(out).string()), std::string::npos) << w;
        EXPECT_EQ(w.find('\n'), std::string::npos) << w;
      }
    }
  }
  ComparisonCheckpoint::remove(out);
  EXPECT_FALSE(ComparisonCheckpoint::exists(out));
  EXPECT_THROW(ComparisonCheckpoint::load(out, o, params), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

// Every controller is checked before the first slope: a bad third one is refused before the rows
// of the first two are computed.
TEST(ControllerComparison, ABadLastControllerIsRefusedBeforeAnyRow) {
  const ModelPtr m = make_model("arc-foot");
  ComparisonOptions o;
  o.controllers = {"passive", "torque:0.1", "pid:1"};
  o.slope_min = 0.07;
  o.slope_max = 0.08;
  o.slopes = 2;
  o.basin_cells = 4;
  o.effort_starts = 1;
  o.threads = 1;
  std::atomic<int> rows{0};
  try {
    compare_controllers(m, {}, o, [&] { ++rows; });
    ADD_FAILURE() << "pid:1 accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "controller");
    EXPECT_NE(std::string(e.what()).find("pid:1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(rows.load(), 0);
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
