// saunter train: DDPG with prioritized replay, or Ape-X DPG, on the walking MDP (docs/learning.md).
// Writes the best policy (by evaluation success) and the learning curve (CSV + meta.json); Ctrl-C
// stops cleanly, still writes them, and leaves a checkpoint that --resume continues.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include "commands.hpp"
#include "learning_setup.hpp"
#include "sigint_guard.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/run_metadata.hpp"

namespace saunter::cli {
namespace {

struct TrainArgs {
  TrainingFlags flags;
  std::string out = "policy.json";
  std::string log = "curve.csv";
  std::string checkpoint;
  bool resume = false;
};

void write_curve(const std::string& path, const std::vector<learn::LogRow>& rows, const nlohmann::json& meta) {
  CsvWriter csv(path, {"wall_time", "env_steps", "updates", "episodes", "mean_return", "fall_rate", "success_rate",
                       "walked_rate", "converged_rate", "critic_loss", "mean_q", "param_sigma"});
  for (const auto& r : rows) {
    csv << r.wall_time << r.env_steps << r.updates << r.episodes << r.mean_return << r.fall_rate << r.score.success
        << r.score.walked << r.score.converged << r.critic_loss << r.mean_q << r.param_sigma;
    csv.end_row();
  }
  csv.commit();
  write_metadata_beside(path, meta);
}

int run_train(TrainArgs& a) {
  a.flags.finalize();
  if (a.out.empty() || a.log.empty()) throw std::invalid_argument("--out and --log must name files");
  if (a.checkpoint.empty()) a.checkpoint = a.out + ".ckpt";
  if (a.resume && !std::filesystem::exists(a.checkpoint))
    throw std::invalid_argument("--resume: no checkpoint " + a.checkpoint);
  const LearningSetup setup(a.flags);
  learn::Trainer trainer(a.flags.trainer, [&](int) { return setup.make_env(); });
  const nlohmann::json params = a.flags.describe();
  trainer.set_identity(params.dump());
  trainer.set_checkpoint(a.checkpoint);
  if (a.resume) trainer.resume(a.checkpoint);

  nlohmann::json meta = {{"command", command_line()},
                         {"version", saunter_version()},
                         {"seed", a.flags.seed},
                         {"parameters", params},
                         {"evaluation_cases", setup.evaluation_set().cases.size()}};
  const bool tty = isatty(fileno(stderr)) != 0;
  auto on_row = [&](const learn::LogRow& r) {
    write_curve(a.log, trainer.result().log, meta);  // the row is in the log already
    if (tty)
      std::cerr << std::fixed << std::setprecision(1) << "[" << std::setw(6) << r.wall_time << " s] updates " << r.updates
                << "  steps " << r.env_steps << "  episodes " << r.episodes << "  success "
                << std::setprecision(3) << r.score.success << "  walked " << r.score.walked << "\n";
  };
  SigintGuard guard;
  const learn::TrainingResult res = trainer.run(setup.evaluator(), on_row, guard.flag());
  write_curve(a.log, res.log, meta);

  setup.to_policy(res.best_actor, training_record(a.flags, res, trainer.env_steps())).save(a.out);
  std::cout << "trained " << a.flags.algo << " (seed " << a.flags.seed << "): " << res.stop_reason << " after "
            << (res.log.empty() ? 0L : res.log.back().updates) << " updates, " << trainer.env_steps() << " steps, "
            << std::fixed << std::setprecision(1) << (res.log.empty() ? 0.0 : res.log.back().wall_time) << " s\n"
            << "best policy (" << res.best_updates << " updates): success " << std::setprecision(3) << res.best.success
            << ", walked " << res.best.walked << " of " << setup.evaluation_set().cases.size() << " evaluation cases -> "
            << a.out << "\n";
  if (res.interrupted) {
    std::cerr << "saunter: interrupted; the checkpoint " << a.checkpoint << " continues with --resume\n";
    return kExitInterrupted;
  }
  return 0;
}

}  // namespace

Action add_train(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  a->flags.add_to(app);
  app.add_option("--out", a->out, "best policy (saunter-policy JSON)")->capture_default_str();
  app.add_option("--log", a->log, "learning curve CSV (meta.json beside)")->capture_default_str();
  app.add_option("--checkpoint", a->checkpoint, "checkpoint file (default: <out>.ckpt)");
  app.add_flag("--resume", a->resume, "continue from the checkpoint with the same flags");
  return [a] { return run_train(*a); };
}

}  // namespace saunter::cli
