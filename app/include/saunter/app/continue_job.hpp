#pragma once
/// Job `continue`: follow a gait over a slope interval by pseudo-arclength continuation, with its
/// period doublings (and the cascade above them), folds, tori and the end of walking.
#include <optional>
#include <string>

#include "saunter/analysis/continuation.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"

namespace saunter::app {

struct ContinueOptions {
  ModelSpec model;
  std::optional<double> slope_min, slope_max;  ///< [rad]; default per model (continue_default_range)
  std::optional<double> slope;                 ///< start slope [rad]; default per model, clamped into the interval
  std::string guess;                           ///< start guess "v1,v2,..."; "": the most stable gait a seeded search finds
  int period = 1;                              ///< period of the start gait
  int max_period = 8;                          ///< switch branches at period doublings up to this period
  unsigned long long seed = 1;                 ///< seed of the start search
  double step = 2e-3;                          ///< initial arclength step
  bool one_direction = false;                  ///< follow increasing slope only
  std::string controller = "passive";
  std::string out = "branches.csv";            ///< branch points CSV
  std::string special = "special_points.csv";  ///< special points CSV

  /// Every option's range (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `continue`, for every front end.
const OptionSpec<ContinueOptions>& continue_options_spec();

/// Default interval and start slope of a model [rad].
struct SlopeRange {
  double lo, hi, start;
};
SlopeRange continue_default_range(const std::string& model);

class ContinueResult final : public JobResult {
 public:
  ContinueOptions options;
  ModelPtr model;
  std::string controller;
  analysis::ContinuationOptions continuation;  ///< as resolved (interval, steps)
  double start_slope = 0.0;
  std::string start_source;                    ///< "" if no start gait was found
  analysis::ContinuationResult result;
  nlohmann::json meta;

  /// The branches CSV's columns: every point of every branch.
  ResultTable branches_table() const;
  /// The special points CSV's columns.
  ResultTable special_table() const;
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

ContinueResult run_continue(const ContinueOptions& options, const RunContext& ctx);

/// Runs of consecutive stable points of a branch as slope intervals.
std::vector<std::pair<double, double>> stable_intervals(const analysis::Branch& b);

}  // namespace saunter::app
