#include <filesystem>

#include "detail/study_report.hpp"
#include "saunter/app/learning_study_job.hpp"
#include "saunter/learn/trainer.hpp"

// Section 5: the Table 2 learning study.
namespace saunter::app::detail {
namespace fs = std::filesystem;
namespace {

// Table 2's columns: units per noise kind of a preset.
std::string allocation(const std::string& preset) {
  int n[3] = {0, 0, 0};
  for (const auto& u : learn::unit_allocation(preset)) ++n[static_cast<int>(u.kind)];
  return std::to_string(n[0]) + " / " + std::to_string(n[1]) + " / " + std::to_string(n[2]);
}

}  // namespace

void section_learning(std::ostream& md, const StudyResult& r, StudyFindings& f) {
  const fs::path root = r.options.out;
  const LearningStudyOptions& l = r.options.learning;
  const auto t = CsvTable::read(root / "learning/summary.csv");
  f.have_learning = true;
  md << "## 5. The Table 2 learning study\n\n";
  md << "Each noise allocation of the seed's Table 2 trained on the walking MDP (docs/learning.md) for " << l.seeds
     << (l.seeds == 1 ? " seed" : " seeds") << " (" << l.first_seed;
  if (l.seeds > 1) md << " to " << l.first_seed + static_cast<std::uint64_t>(l.seeds) - 1;
  std::string budget = l.training.budget;  // "10000-updates" (validate() allows only update budgets)
  budget = budget.substr(0, budget.find_first_not_of("0123456789"));
  md << "), lock-step (every run bit-identical for its seed), at most " << budget
     << " learner updates per run, scored on the validation set every " << l.training.trainer.eval_every
     << " updates and stopped at the first evaluation whose success rate reaches " << num(l.threshold, 3)
     << "; training and evaluation starts perturbed by up to " << num(100 * l.training.env.perturbation, 3) << "% and "
     << num(100 * l.training.eval.perturbation, 3)
     << "% per coordinate (`learning/summary.csv`, `learning/curves.csv`, the runs and their policies in "
        "`learning/runs/`). Time is counted in learner updates and environment steps, which a seed fixes; the "
        "wall time is this machine's, beside them, and no conclusion below rests on it. An Ape-X run makes "
     << "several environment steps per update (its sample-to-insert ratio), DDPG one.\n\n";
  md << "| preset | Gaussian / OU / parameter units | runs reaching " << num(l.threshold, 3)
     << " | updates to it: median (min - max) | env. steps: median | best success, evaluation set: median | "
        "wall time to it: median | paper |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& preset : l.presets) {
    StudyFindings::Preset p;
    std::vector<double> u, st, best, wall;
    double umin = INFINITY, umax = -INFINITY;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t.at(i, "preset") != preset) continue;
      ++p.runs;
      const bool reached = t.at(i, "reached") == "1";
      p.reached += reached ? 1 : 0;
      const double ui = reached ? numd(t, i, "updates_to_threshold") : INFINITY;
      u.push_back(ui);
      umin = std::min(umin, ui), umax = std::max(umax, ui);
      st.push_back(reached ? numd(t, i, "steps_to_threshold") : INFINITY);
      best.push_back(numd(t, i, "best_evaluation_success"));
      if (reached) wall.push_back(numd(t, i, "time_to_threshold"));
    }
    p.updates = median_of(u), p.steps = median_of(st), p.best = median_of(best);
    f.learning[preset] = p;
    const double wall_median = median_of(wall);
    md << "| " << preset << " | " << allocation(preset) << " | " << p.reached << " / " << p.runs << " | " << count(p.updates);
    if (p.runs > 1) md << " (" << count(umin) << " - " << count(umax) << ")";
    md << " | " << count(p.steps) << " | " << num(p.best, 3) << " | "
       << (std::isfinite(wall_median) ? num(wall_median, 3) + " s wall" + (p.reached < p.runs ? " (reached runs)" : "")
                                      : std::string("-"))
       << " | " << num(paper_hours(preset), 2) << " h |\n";
  }
  md << "\nA run that does not reach the threshold within its budget counts as slower than every run that does "
        "(\"not reached\" as a median: fewer than half the runs reached it).\n\n";
  if (const auto* s = find_stage(r, "learning")) md_figures(md, *s, "learning curves");
}

}  // namespace saunter::app::detail
