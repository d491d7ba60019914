#pragma once
/// Job `fixed-point`: period-k gaits at one slope, from a guess (Newton) or without one (a seeded
/// multi-start search), with their Floquet multipliers and stability.
#include <string>
#include <vector>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"

namespace saunter::app {

struct FixedPointOptions {
  ModelSpec model;
  double slope = NAN;                 ///< [rad], required
  std::string guess;                  ///< "v1,v2,..." section state for Newton; "": search
  int period = 1;                     ///< k: fixed points of P^k
  int starts = 200;                   ///< random starts of the search
  unsigned long long seed = 1;        ///< seed of the search's start sampler
  double tolerance = 1e-11;           ///< Newton tolerance on max|P^k(s) - s|
  std::string controller = "passive";
  std::string out = "fixed_points.csv";  ///< one row per orbit point

  /// Every option's range (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `fixed-point`, for every front end.
const OptionSpec<FixedPointOptions>& fixed_point_options_spec();

class FixedPointResult final : public JobResult {
 public:
  FixedPointOptions options;
  ModelPtr model;
  std::string controller;
  bool from_guess = false;
  std::vector<analysis::FixedPoint> fixed_points;  ///< most stable first (search) or the one from the guess
  nlohmann::json meta;
  bool stopped = false;  ///< the search was stopped (RunContext::stop) before its last start
  long starts_done = 0;  ///< starts the search finished

  bool complete() const override { return !stopped; }
  bool reports_when_incomplete() const override { return true; }
  std::string interruption() const override;
  /// The CSV's columns: one row per orbit point of each gait (one row for a start that did not converge).
  ResultTable table() const;
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

FixedPointResult run_fixed_point(const FixedPointOptions& options, const RunContext& ctx);

}  // namespace saunter::app
