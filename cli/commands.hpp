#pragma once
// One function per subcommand: registers its flags and returns the command to run after parsing.
#include <string_view>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"

namespace saunter::cli {

Command add_simulate(CLI::App& app);
Command add_models(CLI::App& app);
Command add_bifurcation(CLI::App& app);
Command add_fixed_point(CLI::App& app);
Command add_continue(CLI::App& app);
Command add_design_map(CLI::App& app);
Command add_compare(CLI::App& app);
Command add_metastability(CLI::App& app);
Command add_basin(CLI::App& app);
Command add_basin_sweep(CLI::App& app);
Command add_evaluate(CLI::App& app);
Command add_train(CLI::App& app);
Command add_learning_study(CLI::App& app);
Command add_plot(CLI::App& app);
Command add_study(CLI::App& app);

/// Registers every subcommand above on `app`, in the order of `saunter --help`; when `only` names
/// one of them, that one alone (what a run parses: the others' flags cost a few milliseconds of
/// every start, a tenth of a short `simulate`).
std::vector<std::pair<CLI::App*, Command>> add_commands(CLI::App& app, std::string_view only = {});

}  // namespace saunter::cli
