#pragma once
/// Job `learning-study`: the seed's Table 2 study. Trains each noise allocation (DDPG+PER and the
/// Ape-X DPG presets) for several seeds; learning curves (success rate against wall time and
/// updates) and a summary: wall time, updates and environment steps to the success threshold,
/// final and best success, with the paper's learning times beside them. Each finished run is kept
/// in <out>/runs/, so an interrupted study resumes where it stopped.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saunter/analysis/first_passage_estimate.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/training_spec.hpp"

namespace saunter::app {

struct LearningStudyOptions {
  /// Every run's settings; algo, actors, seed and stop_at are set per run, and lockstep applies to
  /// the Ape-X runs (DDPG always runs in one thread).
  TrainingSpec training;
  std::vector<std::string> presets{"ddpg", "apex-2", "apex-4", "apex-6"};
  int seeds = 20;                ///< seeds per preset, in [1, 100] (20: issue 27, the power analysis)
  std::uint64_t first_seed = 1;  ///< seeds are first_seed, first_seed + 1, ...
  double threshold = 0.95;       ///< success rate that counts as learned, in (0, 1]
  bool full_budget = false;      ///< keep training after the threshold
  /// On rough ground, the final policy's mean first-passage time (LearningSetup::first_passage):
  /// mfpt_walks walks (0: not scored), each at most mfpt_steps, from the passive gait nearest
  /// mfpt_slope (default: three quarters up the training slopes, 0.125 rad by default, where the
  /// passive gait nears the end of its stable range and rough ground makes walkers fall).
  long mfpt_walks = 200;
  long mfpt_steps = 2000;
  std::optional<double> mfpt_slope;
  /// mfpt_slope, or its default.
  double mfpt_slope_or_default() const;
  // Statistics over seeds (learning_statistics.hpp); they change no run, so finished runs are kept.
  std::string statistic = "iqm";  ///< aggregate over seeds: iqm or median
  long bootstrap = 50000;         ///< bootstrap resamples per interval, >= 1000
  std::uint64_t stats_seed = 1;   ///< seed of the bootstrap and permutation draws
  bool intervals = true;          ///< confidence intervals and verdicts (need seeds >= 2)
  std::string out = "learning-study";  ///< output directory

  /// Every option's range (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `learning-study`, for every front end.
const OptionSpec<LearningStudyOptions>& learning_study_options_spec();

struct LearningStatistics;

/// One finished run of the study.
struct StudyRun {
  std::string preset;
  std::uint64_t seed = 0;
  bool reached = false;
  double time_to_threshold = NAN, updates_to_threshold = NAN, steps_to_threshold = NAN;
  /// Success of the best policy (selected on the validation set) and of the final one, on the
  /// validation set (where the threshold is judged) and on the evaluation set.
  double best_validation = NAN, best_evaluation = NAN, final_validation = NAN, final_evaluation = NAN;
  double wall_time = NAN, updates = NAN, env_steps = NAN;
  /// On rough ground (with mfpt_walks > 0): the final policy's mean first-passage time.
  std::optional<analysis::FirstPassageEstimate> final_passage;
  std::vector<learn::LogRow> curve;
};

class LearningStudyResult final : public JobResult {
 public:
  LearningStudyOptions options;
  std::vector<StudyRun> runs;  ///< finished runs (all of them unless interrupted)
  bool interrupted = false;
  nlohmann::json meta;
  /// Over the finished runs: aggregates with intervals, comparisons with the baseline, verdicts.
  std::shared_ptr<const LearningStatistics> statistics;

  bool complete() const override { return !interrupted; }
  bool reports_when_incomplete() const override { return true; }
  /// summary.csv's columns: one row per finished run (preset, seed, reached, the threshold's time,
  /// updates and steps, best and final success, totals, paper_hours).
  ResultTable summary_table() const;
  /// curves.csv's columns: each finished run's learning curve, after its preset and seed.
  ResultTable curves_table() const;
  /// statistics.csv and (with intervals) comparisons.csv: learning_statistics.hpp.
  ResultTable statistics_table() const;
  ResultTable comparisons_table() const;
  /// profiles.csv (performance profiles with bands) and curve_statistics.csv (the learning curve's
  /// aggregate over seeds with its interval at each evaluation): learning_statistics.hpp.
  ResultTable profiles_table() const;
  ResultTable curve_statistics_table() const;
  /// curves.csv, summary.csv, statistics.csv, profiles.csv, curve_statistics.csv and comparisons.csv
  /// over the finished runs (also for a stopped study).
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
  std::string interruption() const override {
    return "interrupted; rerun the same command to resume (finished runs are kept)";
  }
};

LearningStudyResult run_learning_study(const LearningStudyOptions& options, const RunContext& ctx);

/// OptionError on `field` unless `preset` is a noise allocation the trainer knows (a name or a
/// list such as gaussian:2,ou:1,parameter:1).
void check_preset(const std::string& preset, const std::string& field);

/// The seed paper's learning time of a preset (Table 2) [h]; NaN for others.
double paper_hours(const std::string& preset);

}  // namespace saunter::app
