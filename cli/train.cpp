// saunter train: DDPG with prioritized replay, or Ape-X DPG, on the walking MDP (docs/learning.md).
// Writes the best policy (by evaluation success) and the learning curve (CSV + meta.json); Ctrl-C
// stops cleanly, still writes them, and leaves a checkpoint that --resume continues.
#include <unistd.h>

#include <cstdio>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "job_command.hpp"
#include "saunter/app/train_job.hpp"

namespace saunter::cli {
namespace {

// One line per evaluation on a terminal.
void print_row(const learn::LogRow& r) {
  std::cerr << std::fixed << std::setprecision(1) << "[" << std::setw(6) << r.wall_time << " s] updates " << r.updates
            << "  steps " << r.env_steps << "  episodes " << r.episodes << "  success " << std::setprecision(3)
            << r.score.success << "  walked " << r.score.walked << "\n";
  std::cerr.unsetf(std::ios::floatfield);
}

}  // namespace

Command add_train(CLI::App& app) {
  return job_command(app, app::train_options_spec(), &app::run_train, JobCommandSettings{.resume = true, .json_help = ""},
                     [](app::TrainOptions& o) {
                       if (isatty(fileno(stderr))) o.on_row = print_row;
                     });
}

}  // namespace saunter::cli
