#pragma once
/// Job `compare`: closed loops side by side over a slope grid (the seed paper's comparison): gait,
/// stability, basin share of a standard slice, convergence from Table 3 states a and b, cost.
#include <map>
#include <string>
#include <vector>

#include "saunter/analysis/controller_comparison.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/terrain_settings.hpp"

namespace saunter::app {

struct CompareOptions {
  ModelSpec model;
  /// Controllers, slope grid, basin and walk settings, seed (its `threads` come from the context).
  analysis::ComparisonOptions comparison;
  std::string out = "compare.csv";  ///< one row per controller and slope
  /// Rough terrain (default flat) under the walks from Table 3 a, b and the perturbed starts; the
  /// gait, its stability and the basin slice stay on the flat slope.
  TerrainSettings terrain;

  /// Every option's range (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `compare`, for every front end.
const OptionSpec<CompareOptions>& compare_options_spec();

class CompareResult final : public JobResult {
 public:
  CompareOptions options;
  analysis::ComparisonOptions comparison;  ///< as run
  ModelPtr model;
  std::vector<analysis::ComparisonRow> rows;  ///< of the finished slopes, in grid order
  nlohmann::json meta;
  long resumed_slopes = 0;  ///< taken from the checkpoint
  long slopes_done = 0;     ///< finished, resumed ones included
  std::string interrupted_note;

  bool complete() const override { return slopes_done == comparison.slopes; }
  std::string interruption() const override { return interrupted_note; }

  /// Slope interval of stable walking per controller: the lowest and highest grid slope whose row
  /// is assessed "stable" (a stable gait that some start of the basin slice reaches).
  std::map<std::string, std::pair<double, double>> stable_intervals() const;
  /// The CSV and its meta.json; removes the checkpoint. Nothing if incomplete (the checkpoint
  /// `<out>.partial` keeps the finished slopes for --resume).
  /// The CSV's columns: one row per controller and slope.
  ResultTable table() const;
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

CompareResult run_compare(const CompareOptions& options, const RunContext& ctx);

}  // namespace saunter::app
