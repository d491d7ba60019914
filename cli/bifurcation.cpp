// saunter bifurcation: final-state (orbit) diagram over slope with the largest Lyapunov exponent;
// orbit CSV, optional per-slope summary CSV, meta.json; interruptible (Ctrl-C) and resumable.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/bifurcation_job.hpp"

namespace saunter::cli {

Command add_bifurcation(CLI::App& app) {
  return job_command(app, app::bifurcation_options_spec(), &app::run_bifurcation, JobCommandSettings{.threads = true, .resume = true});
}

}  // namespace saunter::cli
