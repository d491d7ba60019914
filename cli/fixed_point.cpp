// saunter fixed-point: period-k gaits at one slope, from a guess (Newton) or without one (search),
// with their Floquet multipliers and stability.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/fixed_point_job.hpp"

namespace saunter::cli {

Command add_fixed_point(CLI::App& app) {
  return job_command(app, app::fixed_point_options_spec(), &app::run_fixed_point, JobCommandSettings{.json_help = "print one JSON document on stdout"});
}

}  // namespace saunter::cli
