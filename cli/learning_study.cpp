// saunter learning-study: the seed's Table 2 study. Trains each noise allocation (DDPG+PER and the
// Ape-X DPG presets) for several seeds, and writes the learning curves and a summary next to the
// paper's learning times. Each finished run is kept in <out>/runs/, so an interrupted study
// resumes where it stopped.
#include <memory>

#include "commands.hpp"
#include "saunter/app/learning_study_job.hpp"
#include "training_flags.hpp"

namespace saunter::cli {

Command add_learning_study(CLI::App& app) {
  auto o = std::make_shared<app::LearningStudyOptions>();
  add_training_flags(app, o->training);
  for (const char* per_run : {"--algo", "--actors", "--seed", "--stop-at"})
    app.remove_option(app.get_option(per_run));
  app.add_option("--presets", o->presets, "noise allocations: ddpg, apex-2, apex-4, apex-6 or custom lists")
      ->delimiter(' ')
      ->capture_default_str();
  app.add_option("--seeds", o->seeds, "seeds per preset")->capture_default_str();
  app.add_option("--first-seed", o->first_seed, "seeds are first-seed, first-seed + 1, ...")->capture_default_str();
  app.add_option("--threshold", o->threshold, "success rate that counts as learned")->capture_default_str();
  app.add_flag("--full-budget", o->full_budget, "keep training after the threshold (final success over the whole budget)");
  app.add_option("--out", o->out, "output directory (summary.csv, curves.csv, runs/)")->capture_default_str();
  return {[o] {
            const Session s(0, false, true);
            return finish(app::run_learning_study(*o, s.context()), false);
          },
          {{"batch_size", "--batch"}, {"eval_threads", "--threads"}, {"eval_seed", "--eval-seed"}}};
}

}  // namespace saunter::cli
