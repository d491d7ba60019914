#include <algorithm>
#include <filesystem>
#include <map>

#include "detail/study_report.hpp"
#include "saunter/app/learning_study_job.hpp"

// Section 6: the paper's claims, each judged from the numbers of the sections above.
namespace saunter::app::detail {
namespace {

std::string range_text(const std::map<std::string, std::pair<double, double>>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? "none" : interval(it->second.first, it->second.second);
}

double width(const std::map<std::string, std::pair<double, double>>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? -1.0 : it->second.second - it->second.first;
}

// 1. passive walking down slopes
void claim_passive(std::ostream& md, const StudyFindings& f) {
  std::string iv;
  double total = 0;
  for (const auto& [lo, hi] : f.passive_stable) {
    if (!iv.empty()) iv += ", ";
    iv += interval(lo, hi, 5), total += hi - lo;
  }
  md << "| The passive biped with arc feet walks down slopes (a stable passive gait) | stable period-1 gait for slope in "
     << (iv.empty() ? "no interval" : iv) << " rad (continuation); walking up to " << num(f.last_walk, 5)
     << " rad (orbit diagram) | " << (total > 0 ? "supported" : "not supported") << " |\n";
}

// 2-3. Ape-X DPG against DDPG+PER, one row per Ape-X preset and claim: the verdict is that of the
// comparison (learning_statistics.hpp): the interval of P(the preset does better) and the
// permutation test both on one side, or "not separable" with the seeds that would separate it.
// One task's learning study as the claims read it.
struct TaskStats {
  const LearningStatistics& st;
  const LearningStudyOptions& l;
  const std::vector<std::string>& presets;
  std::string where;  ///< "" (the hard task, flat) or " on rough ground"
  std::string section;  ///< the report's section
};

std::string aggregates_text(const TaskStats& t, const std::string& apex, const std::string& measure, int digits) {
  const LearningStatistics& st = t.st;
  const std::string base = st.comparisons.empty() ? std::string("ddpg") : st.comparisons.front().baseline;
  return (st.statistic == "iqm" ? std::string("IQM") : st.statistic) + (st.intervals ? " [95%]" : "") + ": " + base +
         " " + with_interval(st.aggregate(base, measure)->value, digits) + ", " + apex + " " +
         with_interval(st.aggregate(apex, measure)->value, digits);
}

std::string improvement_text(const PresetComparison* c, const std::string& what) {
  if (!c) return "";
  return "; P(" + what + ") " + with_interval(c->improvement, 3) + ", permutation p " + num(c->p_value, 2);
}

void claim_apex(std::ostream& md, const TaskStats& t, const std::string& apex) {
  const LearningStatistics& st = t.st;
  const int seeds = t.l.seeds;
  const std::string over = " over " + std::to_string(seeds) + (seeds == 1 ? " seed" : " seeds") + " per preset";
  const PresetComparison *upd = st.comparison(apex, "updates_to_threshold"),
                         *steps = st.comparison(apex, "steps_to_threshold"),
                         *best = st.comparison(apex, "best_evaluation_success"),
                         *mfpt = st.comparison(apex, "final_mfpt");
  const std::string none = "not separable (" + std::to_string(seeds) + (seeds == 1 ? " seed" : " seeds") +
                           " per preset, reported without intervals; a verdict needs at least 2)";
  md << "| Ape-X DPG learns faster than DDPG+PER" << t.where << " (" << apex << "; Table 2: " << num(paper_hours(apex), 2)
     << " h against " << num(paper_hours("ddpg"), 2) << " h) | learner updates to " << num(t.l.threshold, 3) << over
     << " (" << t.section << "), " << aggregates_text(t, apex, "updates_to_threshold", 9)
     << improvement_text(upd, "an " + apex + " run needs fewer updates")
     << "; in environment steps (Ape-X makes several per update) " << aggregates_text(t, apex, "steps_to_threshold", 9)
     << improvement_text(steps, "fewer steps") << " | " << (upd ? verdict_text(*upd) : none) << " |\n";
  md << "| Ape-X DPG learns better than DDPG+PER" << t.where << " (" << apex << ") | best success on the evaluation set"
     << over << ", " << aggregates_text(t, apex, "best_evaluation_success", 3)
     << improvement_text(best, "an " + apex + " run scores higher") << " | " << (best ? verdict_text(*best) : none)
     << " |\n";
  if (!st.aggregate(apex, "final_mfpt")) return;
  md << "| Ape-X DPG's final policy walks longer" << t.where << " (" << apex
     << "; not a claim of the seed) | the final policy's mean first-passage time in steps" << over << ", "
     << aggregates_text(t, apex, "final_mfpt", 3) << improvement_text(mfpt, "an " + apex + " policy walks longer")
     << " | " << (mfpt ? verdict_text(*mfpt) : none) << " |\n";
}

void claims_apex(std::ostream& md, const TaskStats& t) {
  const bool ddpg = std::find(t.presets.begin(), t.presets.end(), "ddpg") != t.presets.end();
  bool any = false;
  for (const auto& p : t.presets)
    if (p != "ddpg" && ddpg) claim_apex(md, t, p), any = true;
  if (!any)
    md << "| Ape-X DPG learns faster and better than DDPG+PER" << t.where
       << " | the learning study did not train both | not tested |\n";
}

// 4. convergence from the Table 3 states
void claim_convergence(std::ostream& md, const StudyFindings& f) {
  std::string txt;
  int wins = 0;
  for (const char* st : {"a", "b"}) {
    auto said = [&](const std::string& c) {
      const std::string k = std::string(st) + "/" + c;
      return f.fell.at(k) ? std::string("fell") : f.settle.at(k) < 0 ? std::string("not settled") : "step " + std::to_string(f.settle.at(k));
    };
    const long p = f.fell.at(std::string(st) + "/policy") ? -1 : f.settle.at(std::string(st) + "/policy");
    const long e = f.fell.at(std::string(st) + "/energy-best") ? -1 : f.settle.at(std::string(st) + "/energy-best");
    wins += p >= 0 && (e < 0 || p < e) ? 1 : 0;
    txt += std::string(txt.empty() ? "" : "; ") + st + ": policy " + said("policy") + ", energy-best " + said("energy-best");
  }
  md << "| The learned policy makes the gait converge faster than energy shaping | settled (section 2) from " << txt
     << " | " << (wins == 2 ? "supported" : wins == 0 ? "not supported" : "partly supported (one of two states)") << " |\n";
}

// 5. basins
void claim_basins(std::ostream& md, const StudyFindings& f) {
  int wins = 0;
  std::string txt;
  for (const char* st : {"a", "b"}) {
    const double p = f.basin_share.at(std::string(st) + "/policy"), e = f.basin_share.at(std::string(st) + "/energy-best");
    wins += p > e ? 1 : 0;
    txt += std::string(txt.empty() ? "" : "; ") + st + ": policy " + num(100 * p, 3) + "%, energy-best " + num(100 * e, 3) + "%";
  }
  const double sp = f.sweep_mean.at("policy"), se = f.sweep_mean.at("energy-best");
  wins += sp > se ? 1 : 0;
  md << "| The learned policy has a larger basin of attraction than energy shaping | converged share of the default "
        "box slice (section 3) through state " << txt << "; mean over the sweep's slopes (the default box slice "
        "through the default state): policy " << num(100 * sp, 3) << "%, energy-best "
     << num(100 * se, 3) << "% | "
     << (wins == 3 ? "supported" : wins == 0 ? "not supported" : "partly supported (" + std::to_string(wins) + " of 3 comparisons)")
     << " |\n";
}

// 6. slope range
void claim_slope_range(std::ostream& md, const StudyFindings& f) {
  const double p = width(f.stable_range, "policy"), e = width(f.stable_range, "energy-best"),
               pa = width(f.sweep_range, "policy"), ea = width(f.sweep_range, "energy-best");
  const int wins = (p > e ? 1 : 0) + (pa > ea ? 1 : 0), ties = (p == e ? 1 : 0) + (pa == ea ? 1 : 0);
  md << "| The learned policy walks stably over a larger range of slopes than energy shaping | stable slope range "
        "(section 4; a non-empty basin in the gait neighbourhood slice): policy " << range_text(f.stable_range, "policy")
     << ", energy-best " << range_text(f.stable_range, "energy-best")
     << " rad; slopes with a non-empty basin in the default box slice through the default state (section 3): policy "
     << range_text(f.sweep_range, "policy") << ", energy-best " << range_text(f.sweep_range, "energy-best") << " rad | "
     << (wins == 2 ? "supported" : wins == 0 && ties == 2 ? "not separated on this slope grid" : wins == 0 ? "not supported" : "partly supported")
     << " |\n";
}

// Not a claim of the seed (issue 26): which controller walks longest on rough ground, at each
// (state, sd) point of section 6 the controller of the largest Monte Carlo MFPT, and whether its
// interval lies above every other's.
void claim_terrain(std::ostream& md, const StudyFindings& f) {
  if (f.terrain.empty()) return;
  std::map<std::string, int> wins;
  int apart = 0, ties = 0;
  std::string txt;
  for (const auto& p : f.terrain) {
    const auto& v = p.by_controller;
    std::size_t best = 0;
    for (std::size_t k = 1; k < v.size(); ++k)
      if (v[k].second.mfpt > v[best].second.mfpt) best = k;
    bool tie = false, above = true;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k == best) continue;
      tie = tie || v[k].second.mfpt == v[best].second.mfpt;  // both without a fall
      above = above && v[best].second.lo > v[k].second.hi;
    }
    if (tie) ++ties;
    else ++wins[v[best].first], apart += above ? 1 : 0;
    txt += std::string(txt.empty() ? "" : "; ") + p.state + " sd " + num(p.sd) + ":";
    for (std::size_t k = 0; k < v.size(); ++k)
      txt += std::string(k ? ", " : " ") + v[k].first + " " + (std::isinf(v[k].second.mfpt) ? std::string("no fall") : num(v[k].second.mfpt, 4));
  }
  const int n = static_cast<int>(f.terrain.size());
  std::string leader;
  int most = 0;
  for (const auto& [c, w] : wins)
    if (w > most) leader = c, most = w;
  std::string verdict;
  if (most == n) verdict = leader + " at every point (" + std::to_string(apart) + " of " + std::to_string(n) + " with its interval above the others')";
  else if (most == 0) verdict = "not separated (no controller fell at any point)";
  else {
    verdict = "mixed:";
    for (const auto& [c, w] : wins) verdict += " " + c + " at " + std::to_string(w) + ",";
    verdict += " " + std::to_string(ties) + " ties, of " + std::to_string(n) + " points";
  }
  md << "| Which controller walks longest on rough ground (not a claim of the seed; issue 26) | largest Monte Carlo "
        "MFPT in steps at each (state, sd) point (section 6): "
     << txt << " | " << verdict << " |\n";
}

}  // namespace

void section_claims(std::ostream& md, const StudyResult& r, const StudyFindings& f, bool policy) {
  md << "## 7. The paper's claims and what this run found\n\n";
  md << "The claims as the seed's summary states them; each verdict is computed from the numbers beside it, "
        "which are those of the sections above.\n\n";
  md << "| claim | this run | verdict |\n|---|---|---|\n";
  claim_passive(md, f);
  const bool rough = !f.learning_rough.empty();
  claims_apex(md, {f.learning_stats, r.options.learning, f.learning, "", rough ? "section 5, the hard task" : "section 5"});
  if (rough)
    claims_apex(md, {f.learning_rough_stats, r.options.learning_rough, f.learning_rough, " on rough ground",
                     "section 5, the rough task"});
  if (!policy) {
    md << "| The learned policy beats energy shaping (faster convergence, larger basin, larger slope range) | the "
          "study ran without a policy | not tested |\n";
  } else {
    claim_convergence(md, f);
    claim_basins(md, f);
    claim_slope_range(md, f);
  }
  claim_terrain(md, f);
  md << "\n";
}

}  // namespace saunter::app::detail
