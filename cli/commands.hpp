#pragma once
// One function per subcommand: registers its options and returns the action to run after parsing.
#include <functional>

#include <CLI/CLI.hpp>

namespace saunter::cli {

using Action = std::function<int()>;

Action add_simulate(CLI::App& app);
Action add_models(CLI::App& app);
Action add_bifurcation(CLI::App& app);
Action add_fixed_point(CLI::App& app);
Action add_continue(CLI::App& app);
Action add_compare(CLI::App& app);
Action add_basin(CLI::App& app);
Action add_basin_sweep(CLI::App& app);
Action add_evaluate(CLI::App& app);
Action add_train(CLI::App& app);
Action add_learning_study(CLI::App& app);

}  // namespace saunter::cli
