// saunter evaluate: a policy (or any controller) on the fixed evaluation set (docs/learning.md):
// per-case CSV + meta.json, and a summary of success by slope and from Table 3 states a and b.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/evaluate_job.hpp"

namespace saunter::cli {

Command add_evaluate(CLI::App& app) {
  return job_command(app, app::evaluate_options_spec(), &app::run_evaluate,
                     JobCommandSettings{.threads = true, .interruptible = false,
                                        .json_help = "print one JSON document on stdout"});
}

}  // namespace saunter::cli
