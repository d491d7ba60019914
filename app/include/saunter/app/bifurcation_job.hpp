#pragma once
/// Job `bifurcation`: the final-state (orbit) diagram over slope with the largest Lyapunov exponent;
/// orbit CSV, optional per-slope summary CSV; interruptible and resumable by slope.
#include <optional>
#include <string>

#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/start_state.hpp"

namespace saunter::app {

struct BifurcationOptions {
  ModelSpec model;
  /// Slope grid, transient, record, chunks, Lyapunov, cluster tolerance. Its `start` is set from
  /// `init`, its `mode` from `mode` and its `threads` from the run context.
  analysis::OrbitDiagramOptions diagram;
  /// start: default (each slope's period-1 gait, continued from the model's default start) | a | b |
  /// v1,v2,... (section state)
  std::string init = "default";
  std::string mode = "fixed";         ///< fixed (every slope from the start) | continue (from the previous slope)
  std::string controller = "passive";
  std::string out = "orbit.csv";      ///< orbit CSV, one row per recorded step
  std::string summary;                ///< per-slope summary CSV ("": none)

  /// Every option's range that needs no model (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `bifurcation`, for every front end.
const OptionSpec<BifurcationOptions>& bifurcation_options_spec();

class BifurcationResult final : public JobResult {
 public:
  BifurcationOptions options;
  analysis::OrbitDiagramOptions diagram;  ///< as run (start, mode, threads resolved)
  ModelPtr model;
  std::string controller;
  StartState start;
  StartState gait_source;  ///< where the period-1 gait is continued from (the model's default start)
  analysis::OrbitDiagram orbits;
  long resumed_slopes = 0;
  nlohmann::json parameters;  ///< what the numbers depend on (checkpoint identity)
  nlohmann::json meta;
  std::string interrupted_note;

  bool complete() const override { return orbits.complete(); }
  /// The orbit and summary CSVs (orbit_points_table, orbit_summary_table) with their meta.json;
  /// removes the checkpoint. Nothing if incomplete.
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
  std::string interruption() const override { return interrupted_note; }
};

BifurcationResult run_bifurcation(const BifurcationOptions& options, const RunContext& ctx);

/// The orbit CSV's columns: slope, step, <section names>, step_period, status, fall_reason. One row
/// per recorded step (status walked); a fall adds one row (status fell, the step that fell, its
/// duration until the fall, blank section columns).
ResultTable orbit_points_table(const WalkerModel& model, const analysis::OrbitDiagram& d);
/// The summary CSV's columns, one row per slope: slope, status, fall_reason, fall_step,
/// period_estimate, lyapunov, mean_step_period, distinct_points, regime, transient_steps, settled,
/// lyapunov_error, lyapunov_steps, gait, gait_spectral_radius (blanks where a value does not apply).
ResultTable orbit_summary_table(const analysis::OrbitDiagram& d);

/// "fixed" | "continue" (or the enumerators' names); OptionError on "mode" otherwise.
analysis::OrbitStartMode parse_orbit_mode(const std::string& mode);

}  // namespace saunter::app
