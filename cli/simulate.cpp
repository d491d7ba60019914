// saunter simulate: walk a model for N steps; per-step CSV, optional trajectory CSV, meta.json.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/simulate_job.hpp"

namespace saunter::cli {

Command add_simulate(CLI::App& app) {
  return job_command(app, app::simulate_options_spec(), &app::run_simulate, JobCommandSettings{.interruptible = false});
}

}  // namespace saunter::cli
