// saunter train: DDPG with prioritized replay, or Ape-X DPG, on the walking MDP (docs/learning.md).
// Writes the best policy (by evaluation success) and the learning curve (CSV + meta.json); Ctrl-C
// stops cleanly, still writes them, and leaves a checkpoint that --resume continues.
#include <unistd.h>

#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "saunter/app/train_job.hpp"
#include "training_flags.hpp"

namespace saunter::cli {
namespace {

struct Flags {
  app::TrainOptions o;
  bool resume = false;
};

// One line per evaluation on a terminal.
void print_row(const learn::LogRow& r) {
  std::cerr << std::fixed << std::setprecision(1) << "[" << std::setw(6) << r.wall_time << " s] updates " << r.updates
            << "  steps " << r.env_steps << "  episodes " << r.episodes << "  success " << std::setprecision(3)
            << r.score.success << "  walked " << r.score.walked << "\n";
  std::cerr.unsetf(std::ios::floatfield);
}

}  // namespace

Command add_train(CLI::App& app) {
  auto f = std::make_shared<Flags>();
  add_training_flags(app, f->o.training);
  app.add_option("--out", f->o.out, "best policy (saunter-policy JSON)")->capture_default_str();
  app.add_option("--log", f->o.log, "learning curve CSV (meta.json beside)")->capture_default_str();
  app.add_option("--checkpoint", f->o.checkpoint, "checkpoint file (default: <out>.ckpt)");
  app.add_flag("--resume", f->resume, "continue from the checkpoint with the same flags");
  app.add_flag("--force", f->o.force, "replace an existing policy, curve and checkpoint instead of refusing");
  return {[f] {
            if (isatty(fileno(stderr))) f->o.on_row = print_row;
            const Session s(0, f->resume, true);
            return finish(app::run_train(f->o, s.context()), false);
          },
          {{"batch_size", "--batch"}, {"eval_threads", "--threads"}, {"eval_seed", "--eval-seed"}}};
}

}  // namespace saunter::cli
