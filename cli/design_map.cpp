// saunter design-map: the PD, fold and torus curves of a passive gait over (slope, a model
// parameter), with their codimension-two points; curves.csv, codim2.csv, meta.json.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/design_map_job.hpp"

namespace saunter::cli {

Command add_design_map(CLI::App& app) {
  return job_command(app, app::design_map_options_spec(), &app::run_design_map,
                     JobCommandSettings{.threads = true, .interruptible = false, .json_help = "print one JSON document on stdout"});
}

}  // namespace saunter::cli
