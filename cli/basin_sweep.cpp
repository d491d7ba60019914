// saunter basin-sweep: basin size over slope. At each slope of a grid, a basin map (direct or cell
// mapping) over the same cells; CSV of the fraction of cells in each attractor's basin and in each
// other outcome, meta.json. Interruptible (Ctrl-C) and resumable by slope.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/basin_sweep_job.hpp"

namespace saunter::cli {

Command add_basin_sweep(CLI::App& app) {
  return job_command(app, app::basin_sweep_options_spec(), &app::run_basin_sweep, JobCommandSettings{.threads = true, .resume = true});
}

}  // namespace saunter::cli
