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

// The runs as learning-study wrote them to summary.csv (the statistics need no curve).
std::vector<StudyRun> read_runs(const CsvTable& t) {
  std::vector<StudyRun> runs;
  for (std::size_t i = 0; i < t.size(); ++i) {
    StudyRun x;
    x.preset = t.at(i, "preset");
    x.reached = t.at(i, "reached") == "1";
    x.updates_to_threshold = numd(t, i, "updates_to_threshold");
    x.steps_to_threshold = numd(t, i, "steps_to_threshold");
    x.time_to_threshold = numd(t, i, "time_to_threshold");
    x.best_evaluation = numd(t, i, "best_evaluation_success");
    if (t.has("final_mfpt")) {  // rough ground: the statistics need the estimate alone (inf: no fall)
      analysis::FirstPassageEstimate e;
      e.mfpt = t.at(i, "final_mfpt") == "inf" ? INFINITY : numd(t, i, "final_mfpt");
      x.final_passage = e;
    }
    runs.push_back(x);
  }
  return runs;
}

// A wall time with its interval, each number as "<n> s wall" (strip_wall_times removes them).
std::string wall_text(const analysis::stats::ConfidenceInterval& ci) {
  auto one = [](double v) { return std::isfinite(v) ? num(v, 3) + " s wall" : censored_number(v); };
  std::string s = one(ci.estimate);
  if (std::isnan(ci.lo)) return s;
  return s + " [" + one(ci.lo) + ", " + one(ci.hi) + "]";
}

// Each preset against the baseline on the reproducible measures (not wall time).
void comparisons_table(std::ostream& md, const LearningStatistics& st) {
  if (st.comparisons.empty()) return;
  md << "Against " << st.comparisons.front().baseline
     << ": P is the probability that a run of the preset does better than one of the baseline (reaches the "
        "threshold sooner, or scores higher; ties count half), with its 95% bootstrap interval and the "
        "permutation test's p-value. A verdict needs both: the interval on one side of 1/2 and p < 0.05 "
        "(docs/learning.md, \"Statistics over seeds\").\n\n";
  md << "| preset | measure | P(does better) [95%] | permutation p | verdict |\n|---|---|---|---|---|\n";
  for (const auto& c : st.comparisons) {
    if (c.measure == "time_to_threshold") continue;
    std::string label;
    for (const auto& m : learning_measures())
      if (m.name == c.measure) label = m.label;
    md << "| " << c.preset << " | " << label << " | " << with_interval(c.improvement, 3) << " | " << num(c.p_value, 2)
       << " | " << verdict_text(c) << " |\n";
  }
  md << "\n";
}

// One task's learning study (stage `stage`): what it trained, the aggregates table, the
// comparisons, the figures; returns its statistics.
LearningStatistics learning_subsection(std::ostream& md, const StudyResult& r, const std::string& stage,
                                       const LearningStudyOptions& l) {
  const fs::path root = r.options.out;
  const auto t = CsvTable::read(root / stage / "summary.csv");
  const bool rough = t.has("final_mfpt");
  md << "Each noise allocation of the seed's Table 2 trained on the walking MDP (docs/learning.md) for " << l.seeds
     << (l.seeds == 1 ? " seed" : " seeds") << " (" << l.first_seed;
  if (l.seeds > 1) md << " to " << l.first_seed + static_cast<std::uint64_t>(l.seeds) - 1;
  std::string budget = l.training.budget;  // "10000-updates" (validate() allows only update budgets)
  budget = budget.substr(0, budget.find_first_not_of("0123456789"));
  md << "), lock-step (every run bit-identical for its seed), " << (l.full_budget ? "" : "at most ") << budget
     << " learner updates per run, scored on the validation set every " << l.training.trainer.eval_every
     << (l.full_budget ? " updates over the whole budget (the time to threshold is the first evaluation at "
                       : " updates and stopped at the first evaluation whose success rate reaches ")
     << num(l.threshold, 3) << (l.full_budget ? ")" : "") << "; training and evaluation starts perturbed by up to "
     << num(100 * l.training.env.perturbation, 3) << "% and " << num(100 * l.training.eval.perturbation, 3)
     << "% per coordinate";
  if (rough)
    md << ", every step's slope drawn about the episode's (`" << l.training.terrain.terrain
       << "`, success: walking all the steps of a case), and each final policy scored by its mean first-passage "
          "time: "
       << l.mfpt_walks << " walks of at most " << l.mfpt_steps << " steps from the passive gait near "
       << num(l.mfpt_slope_or_default(), 3) << " rad (docs/learning.md, \"Tasks\")";
  md << " (`" << stage << "/summary.csv`, `" << stage << "/curves.csv`, the runs and their policies in `" << stage
     << "/runs/`). Time is counted in learner updates and environment steps, which a seed fixes; the wall time is "
        "this machine's, beside them, and no conclusion below rests on it. An Ape-X run makes several environment "
        "steps per update (its sample-to-insert ratio), DDPG one.\n\n";
  LearningStatistics st = learning_statistics(read_runs(t), l);
  const std::string agg = (st.statistic == "iqm" ? std::string("IQM") : st.statistic) + (st.intervals ? " [95%]" : "");
  md << "| preset | Gaussian / OU / parameter units | runs reaching " << num(l.threshold, 3) << " | updates to it: "
     << agg << " | env. steps: " << agg << " | best success, evaluation set: " << agg;
  if (rough) md << " | final policy's MFPT [steps]: " << agg;
  md << " | wall time to it: " << agg << " | paper |\n|---|---|---|---|---|---|" << (rough ? "---|" : "") << "---|---|\n";
  for (const auto& preset : l.presets) {
    auto value = [&](const char* m) { return st.aggregate(preset, m)->value; };
    const PresetAggregate& u = *st.aggregate(preset, "updates_to_threshold");
    md << "| " << preset << " | " << allocation(preset) << " | " << u.reached << " / " << u.runs << " | "
       << with_interval(u.value, 9) << " | " << with_interval(value("steps_to_threshold"), 9) << " | "
       << with_interval(value("best_evaluation_success"), 3) << " | ";
    if (rough) md << with_interval(value("final_mfpt"), 3) << " | ";
    md << wall_text(value("time_to_threshold")) << " | " << num(paper_hours(preset), 2) << " h |\n";
  }
  md << "\n" << (st.statistic == "iqm" ? "IQM: the mean of the middle half of the runs" : "The median over the runs")
     << (st.intervals ? ", with its 95% stratified bootstrap interval (" + std::to_string(l.bootstrap) +
                            " resamples, seed " + std::to_string(l.stats_seed) + ")"
                      : " (no intervals: " + std::to_string(l.seeds) + (l.seeds == 1 ? " seed)" : " seeds)"))
     << ". A run that does not reach the threshold within its budget is censored: it counts as slower than every "
        "run that does, and an aggregate or bound that falls among the censored runs reads \"censored\"";
  if (rough) md << " (an MFPT is censored when the policy did not fall in any of its walks)";
  md << ".\n\n";
  comparisons_table(md, st);
  if (const auto* s = find_stage(r, stage)) md_figures(md, *s, "learning study");
  return st;
}

}  // namespace

void section_learning(std::ostream& md, const StudyResult& r, StudyFindings& f) {
  f.have_learning = true;
  md << "## 5. The Table 2 learning study\n\n";
  const bool both = find_stage(r, "learning_rough") != nullptr;
  if (both) md << "### The hard task: flat ground, starts perturbed by up to 40%\n\n";
  f.learning = r.options.learning.presets;
  f.learning_stats = learning_subsection(md, r, "learning", r.options.learning);
  if (!both) return;
  md << "### The rough task: every step's slope normal about the episode's\n\n";
  f.learning_rough = r.options.learning_rough.presets;
  f.learning_rough_stats = learning_subsection(md, r, "learning_rough", r.options.learning_rough);
}

}  // namespace saunter::app::detail
