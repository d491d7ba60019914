// saunter models: the built-in models with their parameters, defaults and units.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/models_job.hpp"

namespace saunter::cli {

Command add_models(CLI::App& app) {
  return job_command(app, app::models_options_spec(), &app::run_models,
                     JobCommandSettings{.interruptible = false, .json_help = "print one JSON document"});
}

}  // namespace saunter::cli
