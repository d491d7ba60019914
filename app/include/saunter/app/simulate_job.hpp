#pragma once
/// Job `simulate`: walk a model for N steps from a start; per-step CSV, optional trajectory CSV.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saunter/analysis/walk_summary.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/start_state.hpp"
#include "saunter/app/terrain_settings.hpp"
#include "saunter/control/controller.hpp"

namespace saunter::app {

struct SimulateOptions {
  ModelSpec model;
  std::optional<double> slope;        ///< [rad]; default: that of the start state
  std::string init = "default";       ///< start: default | a | b | v1,v2,... (section state)
  long steps = 10;                    ///< steps to attempt, >= 0
  std::optional<double> torque;       ///< constant hip torque [N m] (same as controller "torque:U")
  std::string controller = "passive"; ///< controller spec (docs/control.md)
  std::string out = "steps.csv";      ///< per-step CSV
  std::string trajectory;             ///< trajectory CSV sampled every dt ("": none)
  double dt = 0.01;                   ///< trajectory sampling interval [s]
  double convergence_tol = 1e-8;      ///< period-1 convergence: max-norm of s_{k+1} - s_k
  TerrainSettings terrain;            ///< rough terrain (default flat: every step at the slope)

  /// Every option's range and how they combine (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `simulate`, for every front end.
const OptionSpec<SimulateOptions>& simulate_options_spec();

/// Samples of the full state over a walk (the trajectory CSV's rows).
struct Trajectory {
  std::vector<long> step;
  std::vector<double> t, hip_x, hip_y, u;
  std::vector<StateVector> state;
};

class SimulateResult final : public JobResult {
 public:
  SimulateOptions options;
  ModelPtr model;
  std::string controller;
  StartState start;
  WalkResult walk;
  analysis::WalkSummary summary;
  Trajectory trajectory;     ///< empty unless options.trajectory is set
  nlohmann::json meta;       ///< meta.json of the per-step CSV

  /// The last section state reached (the start if no step was walked).
  StateVector last_section() const;
  /// The per-step CSV's columns: one row per step, the start as step 0.
  ResultTable steps_table() const;
  /// The trajectory CSV's columns (empty unless options.trajectory is set).
  ResultTable trajectory_table() const;
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

/// Validates everything, then walks. Bad input: OptionError / std::invalid_argument.
SimulateResult run_simulate(const SimulateOptions& options, const RunContext& ctx);

}  // namespace saunter::app
