// saunter continue: follow a gait over a slope interval by pseudo-arclength continuation, with its
// period doublings (and the cascade above them), folds, tori and the end of walking.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/continue_job.hpp"

namespace saunter::cli {

Command add_continue(CLI::App& app) {
  return job_command(app, app::continue_options_spec(), &app::run_continue, JobCommandSettings{.interruptible = false, .json_help = "print one JSON document on stdout"});
}

}  // namespace saunter::cli
