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
  return command == "bifurcation" || command == "basin" || command == "evaluate" || command == "learning-study" ||
         command == "compare" || command == "basin-sweep" || command == "train" || command == "metastability";
}

int run_main(int argc, char** argv, saunter::cli::ProcessGroup& group) {
  using namespace saunter::cli;
  set_command_line(argc, argv);
  CLI::App app{"saunter: gait stability of passive and quasi-passive walkers on slopes"};
  // The build names its compiler, type and -march: the CPU it needs (cpu_check.cpp), and why two
  // builds' results may differ in their last digits (docs/performance.md).
  // SAUNTER_SIMD applies to every subcommand, so it is checked before any of them parses or runs.
  std::string simd;
  try {
    simd = saunter::saunter_simd();
  } catch (const saunter::OptionError& e) {
    std::cerr << "saunter: error: " << e.message([](const std::string& f) { return f; }) << "\n";
    return kExitBadInput;
  }
  app.set_version_flag("--version", std::string("saunter ") + saunter::saunter_version() + " (" + saunter::saunter_build() +
                                        "; SIMD " + simd + ")");
  app.require_subcommand(1);
  const std::vector<std::pair<CLI::App*, Command>> commands = add_commands(app, argc > 1 ? argv[1] : "");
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
