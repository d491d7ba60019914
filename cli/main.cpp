// The `saunter` command: a thin client of the application layer (saunter::app). Each subcommand
// parses its flags into a job's options, runs the job and prints; errors are reported here, once,
// by tier: bad input (exit 2), a failed write (exit 1), numerics that could not produce a result
// (exit 3), a broken invariant of ours (internal error, exit 1).
#include <iostream>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "process_group.hpp"
#include "suggestions.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/numerical_failure.hpp"
#include "saunter/util/option_error.hpp"
#ifdef SAUNTER_HAVE_MPI
#include "saunter/dist/job_ended.hpp"
#include "saunter/dist/lost_rank.hpp"
#endif

namespace {

// Runs the parsed subcommand; every error is reported here, once, by tier.
int run_command(const CLI::App& sub, const saunter::cli::Command& cmd) {
  using namespace saunter::cli;
  if (const std::string why = nonsense_value(sub); !why.empty()) {
    std::cerr << "saunter: error: " << why << "\n";
    return kExitBadInput;
  }
  try {
    return cmd.run();
#ifdef SAUNTER_HAVE_MPI
  } catch (const saunter::dist::JobEnded&) {
    return kExitJobEnded;
  } catch (const saunter::dist::LostRank& e) {
    std::cerr << "saunter: error: " << e.what() << "; finished work is in the checkpoint, rerun with --resume\n";
    return kExitFailed;
#endif
  } catch (const saunter::OptionError& e) {
    std::cerr << "saunter: error: " << e.message([&](const std::string& f) { return flag_name(sub, cmd, f); }) << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "saunter: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const saunter::IoError& e) {
    std::cerr << "saunter: error: cannot write " << e.what() << "\n";
    return kExitFailed;
  } catch (const saunter::NumericalFailure& e) {
    std::cerr << "saunter: no result: " << e.what() << "\n";
    return kExitNoResult;
  } catch (const std::bad_alloc&) {
    std::cerr << "saunter: error: out of memory (the request needs more memory than this machine has)\n";
    return kExitFailed;
  } catch (const std::exception& e) {
    std::cerr << "saunter: internal error: " << e.what() << "\n";
    return kExitFailed;
  }
}

// The commands whose loops are shared over MPI ranks (docs/distributed.md); the others run on rank 0 alone.
bool distributed(const std::string& command) {
  return command == "bifurcation" || command == "basin" || command == "evaluate" || command == "learning-study";
}

int run_main(int argc, char** argv, saunter::cli::ProcessGroup& group) {
  using namespace saunter::cli;
  set_command_line(argc, argv);
  CLI::App app{"saunter: gait stability of passive and quasi-passive walkers on slopes"};
  app.set_version_flag("--version", std::string("saunter ") + saunter::saunter_version());
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, Command>> commands;
  auto add = [&](const char* name, const char* help, Command (*reg)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands.emplace_back(sub, reg(*sub));
  };
  add("simulate", "simulate a walk: per-step CSV, optional trajectory CSV", add_simulate);
  add("models", "list the walker models with their parameters and units", add_models);
  add("bifurcation", "final-state (orbit) diagram over slope with the largest Lyapunov exponent", add_bifurcation);
  add("fixed-point", "period-k gaits at one slope with Floquet multipliers (Newton or search)", add_fixed_point);
  add("continue", "continue a gait in slope: period doublings, folds, the cascade, the end of walking", add_continue);
  add("compare", "closed loops side by side over slopes: gait, stability, basin, convergence, cost", add_compare);
  add("basin", "basin of attraction map over a slice of the section: direct, cell mapping or gcm", add_basin);
  add("basin-sweep", "basin size (area or volume fraction per attractor) over slope", add_basin_sweep);
  add("evaluate", "a policy or controller on the fixed evaluation set: success by slope and from Table 3", add_evaluate);
  add("train", "train a hip-torque policy: DDPG with prioritized replay, or Ape-X DPG", add_train);
  add("learning-study", "the seed's Table 2 study: each noise allocation for several seeds, time to learn",
      add_learning_study);
  add("plot", "the standard figure of a CSV saunter wrote, with the gnuplot script that draws it", add_plot);
  add("study", "the seed paper's study in one run: report.md and report.html with figures", add_study);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "saunter: error: " << parse_error_message(app, e, argc, argv) << "\n";
    return kExitBadInput;
  }
  for (auto& [sub, cmd] : commands) {
    if (!sub->parsed()) continue;
    if (group.distributor() && !distributed(sub->get_name())) {
      if (!group.run_alone()) return 0;
      std::cerr << "saunter: note: " << sub->get_name() << " is not shared over MPI ranks; rank 0 runs it alone\n";
    }
    return run_command(*sub, cmd);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace saunter::cli;
  std::unique_ptr<ProcessGroup> group;
  try {
    group = std::make_unique<ProcessGroup>(&argc, &argv);
  } catch (const std::exception& e) {
    std::cerr << "saunter: error: " << e.what() << "\n";
    return kExitFailed;
  }
  const int code = run_main(argc, argv, *group);
  try {
    return group->finish(code);
  } catch (const std::exception& e) {  // a rank lost at the end of the job
    std::cerr << "saunter: error: " << e.what() << "\n";
    return kExitFailed;
  }
}
