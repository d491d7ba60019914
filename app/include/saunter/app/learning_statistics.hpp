#pragma once
/// The learning study's statistics over seeds (issue 27; docs/learning.md, "Statistics over
/// seeds"). Per preset and measure (updates, environment steps and wall time to the threshold, the
/// best policy's success on the evaluation set): the aggregate ({statistic}: IQM or median) with
/// its stratified bootstrap interval. Per preset against the baseline (ddpg, else the first
/// preset): the probability of improvement P (that a run of the preset does better than one of
/// the baseline: reaches the threshold sooner, or scores higher), its bootstrap interval, a
/// permutation p-value, a verdict, and the seeds per preset the power analysis asks for. A run
/// that never reached the threshold is censored: +inf, slower than every run that reached it.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/analysis/stats/stratified_bootstrap.hpp"
#include "saunter/app/learning_study_job.hpp"
#include "saunter/app/result_table.hpp"

namespace saunter::app {

/// One quantity measured per run.
struct LearningMeasure {
  std::string name;      ///< the summary.csv column: updates_to_threshold, ...
  std::string label;     ///< for reports: "updates to the threshold"
  bool lower_is_better;  ///< times: lower; success: higher
};
/// updates_to_threshold, steps_to_threshold, time_to_threshold (wall), best_evaluation_success.
const std::vector<LearningMeasure>& learning_measures();
/// The value of `measure` of a run: +inf for a time to a threshold the run never reached.
double measure_value(const StudyRun& run, const std::string& measure);

struct PresetAggregate {
  std::string preset, measure;
  int runs = 0, reached = 0;
  analysis::stats::ConfidenceInterval value;  ///< lo, hi NaN without intervals; +inf: censored
};

struct PresetComparison {
  std::string preset, baseline, measure;
  analysis::stats::ConfidenceInterval improvement;  ///< P(a run of preset does better than one of baseline)
  double p_value = 1.0;       ///< permutation test of P = 1/2 (two-sided)
  std::string verdict;        ///< "supported", "contradicted" or "not separable" (that the preset does better)
  double seeds_needed = NAN;  ///< per preset, for P as observed (Noether; +inf when P = 1/2); NaN unless not separable
};

/// One point of a performance profile (rliable): the fraction of a preset's runs whose score
/// exceeds `threshold`, with its pointwise bootstrap band.
struct ProfilePoint {
  std::string preset, measure;
  double threshold = 0.0;
  analysis::stats::ConfidenceInterval fraction;  ///< lo, hi NaN without intervals
};

/// The learning curve over seeds at one evaluation: the aggregate of the runs' validation success.
/// A run that stopped at the threshold before `updates` counts with its last success.
struct CurvePoint {
  std::string preset;
  long updates = 0;
  int runs = 0;
  analysis::stats::ConfidenceInterval success;  ///< lo, hi NaN without intervals
};

struct LearningStatistics {
  std::string statistic;  ///< "iqm" or "median"
  bool intervals = true;
  double confidence = 0.95;
  std::vector<PresetAggregate> aggregates;    ///< preset by preset, measure by measure
  std::vector<PresetComparison> comparisons;  ///< every preset but the baseline, measure by measure (with intervals)
  /// Per preset: the profile of the best policy's success (thresholds 0, 0.01, ..., 1) and on rough
  /// ground of the final MFPT (61 thresholds log-spaced from 1 step to 1.5 times the longest).
  std::vector<ProfilePoint> profiles;
  std::vector<CurvePoint> curve;  ///< per preset, at each evaluation's update count

  const PresetAggregate* aggregate(const std::string& preset, const std::string& measure) const;
  const PresetComparison* comparison(const std::string& preset, const std::string& measure) const;
  /// statistics.csv: preset, measure, statistic, runs, reached, estimate, lo, hi (inf: censored).
  ResultTable aggregates_table() const;
  /// {"aggregates": [...], "comparisons": [...]} with the tables' keys; a censored value is the
  /// string "censored", a missing one null.
  nlohmann::json json() const;
  /// comparisons.csv: preset, baseline, measure, p_improvement, lo, hi, p_value, verdict, seeds_needed.
  ResultTable comparisons_table() const;
  /// profiles.csv: preset, measure, threshold, fraction, lo, hi.
  ResultTable profiles_table() const;
  /// curve_statistics.csv: preset, updates, runs, statistic, estimate, lo, hi.
  ResultTable curve_table() const;
};

/// The preset the others are compared with: ddpg if studied, else the first.
std::string baseline_preset(const LearningStudyOptions& o);

/// The statistics of `runs` as `o` asks for them (statistic, bootstrap, stats_seed, intervals);
/// the same numbers for any `threads`.
LearningStatistics learning_statistics(const std::vector<StudyRun>& runs, const LearningStudyOptions& o, int threads = 1);

/// A value for a report: "censored" for +inf, "-" for NaN, else `digits` significant digits.
std::string censored_number(double v, int digits = 4);
/// "1200 [900, censored]", or the value alone without an interval.
std::string with_interval(const analysis::stats::ConfidenceInterval& ci, int digits = 4);
/// The verdict as a report says it: "not separable (about 21 seeds per preset would separate them)".
std::string verdict_text(const PresetComparison& c);

}  // namespace saunter::app
