// saunter basin: a basin-of-attraction map over a slice (or box) of the section state, by direct
// simulation of every cell or by simple / generalized cell mapping; cell CSV, attractor CSV,
// meta.json, PNG image. The direct method is interruptible (Ctrl-C) and resumable by rows.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/basin_job.hpp"

namespace saunter::cli {

Command add_basin(CLI::App& app) {
  return job_command(app, app::basin_options_spec(), &app::run_basin, JobCommandSettings{.threads = true, .resume = true});
}

}  // namespace saunter::cli
