// saunter learning-study: the seed's Table 2 study. Trains each noise allocation (DDPG+PER and the
// Ape-X DPG presets) for several seeds, and writes the learning curves and a summary next to the
// paper's learning times. Each finished run is kept in <out>/runs/, so an interrupted study
// resumes where it stopped.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/learning_study_job.hpp"

namespace saunter::cli {

Command add_learning_study(CLI::App& app) {
  return job_command(app, app::learning_study_options_spec(), &app::run_learning_study, JobCommandSettings{.json_help = ""});
}

}  // namespace saunter::cli
