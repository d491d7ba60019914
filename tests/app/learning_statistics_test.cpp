// The learning study's statistics over seeds from made-up runs: censored runs, the verdicts
// (supported, contradicted, not separable with the seeds that would separate it), and that 3
// seeds against 3 can never be called, however far apart.
#include "saunter/app/learning_statistics.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace saunter::app {
namespace {

StudyRun run(const std::string& preset, double updates, double best) {
  StudyRun r;
  r.preset = preset;
  r.reached = std::isfinite(updates);
  r.updates_to_threshold = r.steps_to_threshold = r.time_to_threshold = r.reached ? updates : NAN;
  r.best_evaluation = best;
  return r;
}

LearningStudyOptions options(int seeds) {
  LearningStudyOptions o;
  o.presets = {"ddpg", "apex-2"};
  o.seeds = seeds;
  o.bootstrap = 2000;
  return o;
}

TEST(LearningStatistics, TenSeedsApartAreSupportedOrContradicted) {
  std::vector<StudyRun> runs;
  for (int k = 0; k < 10; ++k) {
    runs.push_back(run("ddpg", 5000 + 100 * k, 0.6 + 0.01 * k));
    runs.push_back(run("apex-2", 1000 + 100 * k, 0.3 + 0.01 * k));  // faster, but worse
  }
  const LearningStatistics s = learning_statistics(runs, options(10));
  const PresetComparison* faster = s.comparison("apex-2", "updates_to_threshold");
  ASSERT_NE(faster, nullptr);
  EXPECT_EQ(faster->baseline, "ddpg");
  EXPECT_EQ(faster->improvement.estimate, 1.0);
  EXPECT_LT(faster->p_value, 0.01);
  EXPECT_EQ(faster->verdict, "supported");
  const PresetComparison* better = s.comparison("apex-2", "best_evaluation_success");
  EXPECT_EQ(better->improvement.estimate, 0.0);
  EXPECT_EQ(better->verdict, "contradicted");
  EXPECT_EQ(s.comparison("ddpg", "updates_to_threshold"), nullptr);  // the baseline is not compared with itself
  const PresetAggregate* iqm = s.aggregate("apex-2", "updates_to_threshold");
  EXPECT_DOUBLE_EQ(iqm->value.estimate, 1450.0);  // the middle 6 of 1000..1900 (2 dropped at each end)
  EXPECT_LT(iqm->value.lo, 1450.0);
  EXPECT_GT(iqm->value.hi, 1450.0);
}

TEST(LearningStatistics, ThreeSeedsFarApartAreNotSeparable) {
  // The bootstrap interval of P is [1, 1], but the permutation test's p cannot go below 0.1 with
  // 3 runs a side: not separable, and Noether's count for P = 1 is 6 seeds per preset.
  std::vector<StudyRun> runs;
  for (int k = 0; k < 3; ++k) runs.push_back(run("ddpg", 9000 + k, 0.5)), runs.push_back(run("apex-2", 100 + k, 0.5));
  const LearningStatistics s = learning_statistics(runs, options(3));
  const PresetComparison* c = s.comparison("apex-2", "updates_to_threshold");
  EXPECT_EQ(c->improvement.lo, 1.0);
  EXPECT_NEAR(c->p_value, 0.1, 0.01);
  EXPECT_EQ(c->verdict, "not separable");
  EXPECT_EQ(c->seeds_needed, 6.0);
  EXPECT_NE(verdict_text(*c).find("about 6 seeds per preset"), std::string::npos) << verdict_text(*c);
  // equal success everywhere: P = 1/2, no seed count separates it
  const PresetComparison* b = s.comparison("apex-2", "best_evaluation_success");
  EXPECT_EQ(b->improvement.estimate, 0.5);
  EXPECT_TRUE(std::isinf(b->seeds_needed));
}

TEST(LearningStatistics, CensoredRunsAreSlowerThanEveryOther) {
  // ddpg: 2 of 4 never reach it, so its IQM (runs 2 and 3) reaches the censored: "censored".
  // apex-2: one of 4 censored; its IQM is the mean of the middle two, finite.
  std::vector<StudyRun> runs{run("ddpg", 100, 0.5),    run("ddpg", 200, 0.5),    run("ddpg", INFINITY, 0.5),
                             run("ddpg", INFINITY, 0.5), run("apex-2", 300, 0.5), run("apex-2", 400, 0.5),
                             run("apex-2", 500, 0.5),   run("apex-2", INFINITY, 0.5)};
  const LearningStatistics s = learning_statistics(runs, options(4));
  const PresetAggregate* d = s.aggregate("ddpg", "updates_to_threshold");
  EXPECT_EQ(d->reached, 2);
  EXPECT_TRUE(std::isinf(d->value.estimate));
  EXPECT_EQ(censored_number(d->value.estimate), "censored");
  EXPECT_DOUBLE_EQ(s.aggregate("apex-2", "updates_to_threshold")->value.estimate, 450.0);
  // P(apex-2 faster): of 16 pairs, apex-2's 3 finite runs beat ddpg's 2 censored (6) and the
  // censored apex-2 run ties them (1); ddpg's 100 and 200 beat everything of apex-2 (0): 7 / 16.
  EXPECT_DOUBLE_EQ(s.comparison("apex-2", "updates_to_threshold")->improvement.estimate, 7.0 / 16.0);
  EXPECT_NE(with_interval(d->value).find("censored"), std::string::npos);
}

TEST(LearningStatistics, WithoutIntervalsOnlyTheAggregate) {
  LearningStudyOptions o = options(1);
  o.intervals = false;
  o.statistic = "median";
  const LearningStatistics s = learning_statistics({run("ddpg", 100, 0.5), run("apex-2", 50, 0.7)}, o);
  EXPECT_TRUE(s.comparisons.empty());
  EXPECT_EQ(s.aggregate("apex-2", "best_evaluation_success")->value.estimate, 0.7);
  EXPECT_TRUE(std::isnan(s.aggregate("apex-2", "best_evaluation_success")->value.lo));
  EXPECT_EQ(s.aggregates_table().rows(), 8u);
}

// The profile at each threshold is the hand-counted fraction of runs above it, inside its band;
// the final MFPT's profile comes only with runs that have one (rough ground).
TEST(LearningStatistics, ProfilesCountTheRunsAboveEachThreshold) {
  std::vector<StudyRun> runs;
  for (double best : {0.2, 0.5, 0.5, 0.9}) runs.push_back(run("ddpg", 1000, best));
  for (double best : {0.6, 0.7, 0.8, 1.0}) runs.push_back(run("apex-2", 1000, best));
  const LearningStatistics s = learning_statistics(runs, options(4));
  int points = 0;
  for (const ProfilePoint& p : s.profiles) {
    ASSERT_EQ(p.measure, "best_evaluation_success");
    double above = 0;
    for (const auto& r : runs) above += r.preset == p.preset && r.best_evaluation > p.threshold ? 0.25 : 0.0;
    EXPECT_DOUBLE_EQ(p.fraction.estimate, above) << p.preset << " " << p.threshold;
    EXPECT_LE(p.fraction.lo, p.fraction.estimate);
    EXPECT_GE(p.fraction.hi, p.fraction.estimate);
    ++points;
  }
  EXPECT_EQ(points, 2 * 101);  // thresholds 0, 0.01, ..., 1 per preset

  for (auto& r : runs) r.final_passage = analysis::estimate_first_passage(r.preset == "ddpg" ? 10 : 0, 1000.0);
  const LearningStatistics rough = learning_statistics(runs, options(4));
  int mfpt = 0;
  for (const ProfilePoint& p : rough.profiles)
    if (p.measure == "final_mfpt") {
      ++mfpt;
      // ddpg's MFPT is 100 steps; apex-2's policies never fell (+inf), above every threshold.
      EXPECT_EQ(p.fraction.estimate, p.preset == "apex-2" || p.threshold < 100.0 ? 1.0 : 0.0) << p.threshold;
    }
  EXPECT_EQ(mfpt, 2 * 61);
  EXPECT_TRUE(std::isinf(rough.aggregate("apex-2", "final_mfpt")->value.estimate));
}

// The curve's aggregate at each evaluation over the runs, a run that stopped at the threshold
// counting with its last success.
TEST(LearningStatistics, TheCurveCarriesAStoppedRunsLastSuccess) {
  auto with_curve = [](std::vector<double> success) {
    StudyRun r = run("ddpg", 1000, 0.5);
    for (std::size_t k = 0; k < success.size(); ++k) {
      learn::LogRow row;
      row.updates = 1000 * static_cast<long>(k + 1);
      row.score.success = success[k];
      r.curve.push_back(row);
    }
    return r;
  };
  std::vector<StudyRun> runs{with_curve({0.1, 0.2, 0.3}), with_curve({0.2, 0.4, 0.6}), with_curve({0.3, 0.95}),
                             with_curve({0.4, 0.5, 0.7})};
  LearningStudyOptions o = options(4);
  o.presets = {"ddpg"};
  const LearningStatistics s = learning_statistics(runs, o);
  ASSERT_EQ(s.curve.size(), 3u);
  EXPECT_EQ(s.curve[2].updates, 3000);
  EXPECT_EQ(s.curve[2].runs, 4);
  // IQM of 4 runs: the mean of the middle two. At 3000: 0.3, 0.6, 0.95 (kept from 2000), 0.7.
  EXPECT_DOUBLE_EQ(s.curve[0].success.estimate, 0.25);
  EXPECT_DOUBLE_EQ(s.curve[2].success.estimate, 0.65);
  EXPECT_LE(s.curve[2].success.lo, 0.65);
  EXPECT_GE(s.curve[2].success.hi, 0.65);
  o.intervals = false;
  EXPECT_TRUE(std::isnan(learning_statistics(runs, o).curve[0].success.lo));
}

TEST(LearningStatistics, OptionsRefuseOneSeedWithIntervalsFewResamplesAndUnknownStatistics) {
  auto refused = [](LearningStudyOptions o, const std::string& field) {
    try {
      o.validate();
    } catch (const OptionError& e) {
      EXPECT_EQ(e.field(), field);
      return;
    }
    ADD_FAILURE() << field;
  };
  LearningStudyOptions o = options(1);
  refused(o, "seeds");
  o.intervals = false;
  EXPECT_NO_THROW(o.validate());
  o = options(2);
  o.bootstrap = 999;
  refused(o, "bootstrap");
  o = options(2);
  o.statistic = "mean";
  refused(o, "statistic");
  o = options(2);
  o.threshold = 0.0;
  refused(o, "threshold");
  o.threshold = 1.0;
  EXPECT_NO_THROW(o.validate());
}

}  // namespace
}  // namespace saunter::app
