#pragma once
// A subcommand made from its job's option description: the job's flags (OptionFlags), the run's
// --threads / --resume where the job has them, --json, and the run of the job on the options the
// command line gave.
#include <memory>
#include <cstddef>
#include <string>
#include <type_traits>

#include "cli_common.hpp"
#include "option_flags.hpp"
#include "saunter/app/common_options.hpp"

namespace saunter::cli {

/// What a job's subcommand takes besides its options.
struct JobCommandSettings {
  bool threads = false, resume = false;  ///< --threads, --resume
  bool interruptible = true;             ///< the first Ctrl-C asks the job to stop
  /// --json's help ("": the command prints no JSON document).
  std::string json_help = "print one JSON document on stdout instead of the summary";
};

/// `prepare(o)`, if given, sets what only the command line sets (a printer of progress rows).
template <class O, class R, class Prepare = std::nullptr_t>
Command job_command(CLI::App& app, const app::OptionSpec<O>& spec, R (*run)(const O&, const app::RunContext&),
                    const JobCommandSettings& how, Prepare prepare = nullptr) {
  auto flags = std::make_shared<OptionFlags<O>>(app, spec);
  auto run_flags = std::make_shared<OptionFlags<app::RunRequest>>(app, app::run_options_spec(how.threads, how.resume));
  auto json = std::make_shared<bool>(false);
  if (!how.json_help.empty()) app.add_flag("--json", *json, how.json_help);
  const bool interruptible = how.interruptible;
  return {[flags, run_flags, json, run, interruptible, prepare] {
            O o;
            flags->apply(o);
            if constexpr (!std::is_same_v<Prepare, std::nullptr_t>) prepare(o);
            else (void)prepare;  // captured for the other case (clang: -Wunused-lambda-capture)
            app::RunRequest rr;
            run_flags->apply(rr);
            const Session s(rr.threads, rr.resume, interruptible);
            return finish(run(o, s.context()), *json);
          },
          flags->flag_of()};
}

}  // namespace saunter::cli
