// saunter compare: closed loops side by side over a slope grid (the seed paper's comparison).
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/compare_job.hpp"

namespace saunter::cli {

Command add_compare(CLI::App& app) {
  return job_command(app, app::compare_options_spec(), &app::run_compare,
                     JobCommandSettings{.threads = true, .resume = true, .json_help = "print one JSON document on stdout"});
}

}  // namespace saunter::cli
