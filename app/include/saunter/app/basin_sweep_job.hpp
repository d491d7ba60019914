#pragma once
/// Job `basin-sweep`: basin size over slope. At each slope of a grid, a basin map (direct or cell
/// mapping) over the same cells; CSV of the fraction of cells in each attractor's basin and in each
/// other outcome. Interruptible and resumable by slope.
#include <string>
#include <vector>

#include "saunter/app/basin_settings.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/start_state.hpp"

namespace saunter::app {

struct BasinSweepJobOptions {
  ModelSpec model;
  BasinGridSpec grid;
  BasinMethodSettings method;
  std::string init = "default";  ///< base section state: default | a | b | v1,v2,...
  double slope_min = 0.0, slope_max = 0.0;  ///< [rad]
  long slope_count = 0;          ///< evenly spaced slopes, both ends included
  double branch_tol = 0.05;      ///< attractors of neighbouring slopes closer than this are one branch
  std::string controller = "passive";
  std::string out = "basin_sweep.csv";

  /// Every option's range that needs no model (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `basin-sweep`, for every front end.
const OptionSpec<BasinSweepJobOptions>& basin_sweep_options_spec();

class BasinSweepResult final : public JobResult {
 public:
  BasinSweepJobOptions options;
  analysis::BasinSweepOptions sweep;  ///< as run
  ModelPtr model;
  std::string controller;
  StartState base;
  std::vector<analysis::SlopeBasins> slopes;
  long resumed_slopes = 0;
  nlohmann::json meta;
  std::string interrupted_note;

  bool complete() const override { return static_cast<long>(slopes.size()) == sweep.slope_count; }
  /// The CSV's columns: per slope, a row per attractor and one per other outcome (walking, fell,
  /// invalid, outside), NaN where a value does not apply.
  ResultTable table() const;
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
  std::string interruption() const override { return interrupted_note; }
};

BasinSweepResult run_basin_sweep(const BasinSweepJobOptions& options, const RunContext& ctx);

}  // namespace saunter::app
