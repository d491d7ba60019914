#pragma once
// Shared pieces of the subcommands: the model/integrator options and the error convention.
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"

namespace saunter::cli {

/// Exit code for bad input (a flag, a file, a parameter).
inline constexpr int kExitBadInput = 2;

/// --model, --params, --rtol, --integrator, --t-max: the options every simulating command takes.
struct ModelOptions {
  std::string model = "arc-foot";
  std::string params;
  double rtol = 1e-10;
  std::string integrator = "fast";
  std::optional<double> t_max;

  void add_to(CLI::App& app);
  ModelPtr make() const;
  IntegratorOptions integrator_options() const;
};

/// The command line as one shell-quoted string (for meta.json).
std::string command_line();
void set_command_line(int argc, char** argv);

/// Throws std::invalid_argument("slope ...") unless |slope| < pi/2 and finite.
void check_slope(double slope);

/// A start for a walk: section state, slope [rad] and where they came from (for meta.json).
struct StartState {
  StateVector section;
  double slope = 0.0;
  std::string source;
};

/// The start a model walks from when --init is not given: a state on or near its period-1 gait
/// (arc-foot: Table 3 state a; compass-gait: its gait at 3 degrees; simplest: Garcia's long-period
/// gait at 0.009; rimless: the analytic steady rolling at 0.1).
StartState default_start(const WalkerModel& m);

/// The start named by --init: "default", "a" or "b" (seed Table 3, with its slope), or "v1,v2,..."
/// (a section state). `slope` (--slope) overrides the start's slope; with "v1,v2,..." it is required
/// unless `slope_required` is false (the slope is then 0: for commands that sweep the slope). Checks
/// the slope and that the state can start a step; throws std::invalid_argument naming the flag.
StartState resolve_start(const std::string& init, const std::optional<double>& slope, const WalkerModel& m,
                         bool slope_required = true);

}  // namespace saunter::cli
