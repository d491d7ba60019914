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

}  // namespace saunter::cli
