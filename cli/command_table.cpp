// Every subcommand of `saunter` with its one-line help: what main() and the CLI fuzz target parse.
#include "commands.hpp"

#include <algorithm>
#include <iterator>

namespace saunter::cli {
namespace {

struct Entry {
  const char* name;
  const char* help;
  Command (*reg)(CLI::App&);
};

// In the order of `saunter --help`.
constexpr Entry kCommands[] = {
    {"simulate", "simulate a walk: per-step CSV, optional trajectory CSV", add_simulate},
    {"models", "list the walker models with their parameters and units", add_models},
    {"bifurcation", "final-state (orbit) diagram over slope with the largest Lyapunov exponent", add_bifurcation},
    {"fixed-point", "period-k gaits at one slope with Floquet multipliers (Newton or search)", add_fixed_point},
    {"continue", "continue a gait in slope: period doublings, folds, the cascade, the end of walking", add_continue},
    {"design-map", "PD, fold and torus curves of a gait over slope and a model parameter, with codim-2 points",
     add_design_map},
    {"compare", "closed loops side by side over slopes: gait, stability, basin, convergence, cost", add_compare},
    {"basin", "basin of attraction map over a slice of the section: direct, cell mapping or gcm", add_basin},
    {"metastability", "mean first-passage time on rough terrain: Monte Carlo walks and the Markov chain",
     add_metastability},
    {"basin-sweep", "basin size (area or volume fraction per attractor) over slope", add_basin_sweep},
    {"evaluate", "a policy or controller on the fixed evaluation set: success by slope and from Table 3", add_evaluate},
    {"train", "train a hip-torque policy: DDPG with prioritized replay, or Ape-X DPG", add_train},
    {"learning-study", "the seed's Table 2 study: each noise allocation for several seeds, time to learn",
     add_learning_study},
    {"plot", "the standard figure of a CSV saunter wrote, with the gnuplot script that draws it", add_plot},
    {"study", "the seed paper's study in one run: report.md and report.html with figures", add_study},
};

}  // namespace

std::vector<std::pair<CLI::App*, Command>> add_commands(CLI::App& app, std::string_view only) {
  const bool one = std::any_of(std::begin(kCommands), std::end(kCommands), [&](const Entry& e) { return only == e.name; });
  std::vector<std::pair<CLI::App*, Command>> commands;
  for (const Entry& e : kCommands) {
    if (one && only != e.name) continue;
    CLI::App* sub = app.add_subcommand(e.name, e.help);
    commands.emplace_back(sub, e.reg(*sub));
  }
  return commands;
}

}  // namespace saunter::cli
