// saunter plot: the standard figure of a CSV saunter wrote (chosen by the kind its meta.json
// records), drawn by gnuplot from a script written beside the figure that can be edited and rerun.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/plot_job.hpp"

namespace saunter::cli {

Command add_plot(CLI::App& app) {
  return job_command(app, app::plot_options_spec(), &app::run_plot, JobCommandSettings{.interruptible = false});
}

}  // namespace saunter::cli
