// saunter study: the seed paper's study in one run (a pipeline of the other jobs), written as
// DIR/report.md and a self-contained DIR/report.html; finished stages are reused on a rerun.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/study_job.hpp"

namespace saunter::cli {

Command add_study(CLI::App& app) {
  return job_command(app, app::study_options_spec(), &app::run_study,
                     JobCommandSettings{.threads = true, .json_help = "print one JSON document on stdout"});
}

}  // namespace saunter::cli
