#pragma once
// What every subcommand shares: its registration, the flags of the model, the run context of a
// command-line run (Ctrl-C, progress on a terminal, notes on stderr), and how a result is handed
// on (files, then --json or the report, then the exit code).
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/run_context.hpp"

namespace saunter::cli {

inline constexpr int kExitFailed = 1;        ///< the run failed (a file could not be written)
inline constexpr int kExitBadInput = 2;      ///< bad input: a flag, a file, a parameter
inline constexpr int kExitNoResult = 3;      ///< the numerics could not produce a result (nothing written)
inline constexpr int kExitInterrupted = 130; ///< stopped by SIGINT (128 + 2, the shell convention)

/// A registered subcommand: what runs after parsing, and the flags of option fields that are not
/// named "--" + the field with '-' for '_' (e.g. "slope_count" -> "--slopes").
struct Command {
  std::function<int()> run;
  std::map<std::string, std::string> flag_of;
};

/// The flag (or name) a user typed for option `field` of subcommand `sub`.
std::string flag_name(const CLI::App& sub, const Command& cmd, const std::string& field);


/// The command line as one shell-quoted string (for meta.json).
/// What no flag of ours accepts, checked once for every subcommand after parsing: an empty value
/// (`--summary ""`) and a negative seed (which unsigned parsing would wrap to 2^64 - 1). Returns
/// the one-line error, or "" if every given value passes.
std::string nonsense_value(const CLI::App& sub);

std::string command_line();
void set_command_line(int argc, char** argv);

/// The run context of one command-line run: with `interruptible`, the first Ctrl-C asks the job to
/// stop (finished work is kept) and a second one ends the process; progress is drawn on stderr
/// when it is a terminal; notes go to stderr.
class Session {
 public:
  Session(int threads, bool resume, bool interruptible);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  const app::RunContext& context() const { return ctx_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  app::RunContext ctx_;
};

/// Writes the result's files, prints its JSON document (`json`) or its report, and returns the
/// exit code (kExitInterrupted, with the interruption note on stderr, for an incomplete run).
int finish(const app::JobResult& result, bool json);

}  // namespace saunter::cli
