// saunter metastability: the mean first-passage time on rough terrain (docs/metastability.md),
// by Monte Carlo walks and by the Markov chain, over roughness values and controllers.
#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/metastability_job.hpp"

namespace saunter::cli {

Command add_metastability(CLI::App& app) {
  return job_command(app, app::metastability_options_spec(), &app::run_metastability,
                     JobCommandSettings{.threads = true, .resume = true, .json_help = "print one JSON document on stdout"});
}

}  // namespace saunter::cli
