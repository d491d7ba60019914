#include <algorithm>
#include <filesystem>

#include "detail/study_report.hpp"

// Section 6: the mean first-passage time on rough terrain at the slopes of states a and b.
namespace saunter::app::detail {
namespace fs = std::filesystem;
namespace {

// "1731 [1416, 2139]", or "no fall (> lo)" when no walk fell.
std::string mfpt_text(const StudyFindings::Mfpt& m) {
  if (std::isinf(m.mfpt)) return "no fall (> " + num(m.lo, 3) + ")";
  return num(m.mfpt, 4) + " " + interval(m.lo, m.hi, 4);
}

}  // namespace

void section_terrain(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f) {
  const fs::path root = r.options.out;
  md << "## 6. Rough terrain\n\n";
  md << "The mean first-passage time (MFPT: the expected number of steps up to and including the fall) on rough "
        "ground (docs/metastability.md): the slope of every step drawn from a normal distribution about the mean "
        "slope of state a (" << num(r.options.slope_a) << " rad) or b (" << num(r.options.slope_b)
     << " rad) with standard deviation sd, each controller seeing the slope of the step it takes; every walk "
        "starts on the passive period-1 gait at the mean slope. **Method: Monte Carlo** (the metastability job) "
        "for the Monte Carlo column, the claim of section 7 and the solid lines of the figures: "
     << r.options.terrain_walks << " walks per controller, slope and sd, each until it falls or reaches "
     << r.options.terrain_max_steps << " steps (then censored); the MFPT is the steps walked over the falls, with "
        "the 95% Clopper-Pearson interval inverted.";
  const long cells = r.options.terrain_chain_cells;
  if (cells > 0)
    md << " **The Markov chain** for the chain column and the dashed lines: the cells reachable from the gait "
          "without falling (the `reach` mesh) "
       << (cells >= 8 && cells % 2 == 0
               ? "on lattices of " + std::to_string(cells / 2) + "^3 and " + std::to_string(cells) +
                     "^3 cells, the MFPT extrapolated over the two (the coarse lattices smear the state a little every "
                     "step, which shortens the walks, by an amount that falls with the square of the cell's width; "
                     "docs/metastability.md)"
               : "on one lattice of " + std::to_string(cells) + "^3 cells, whose smear of the state shortens the walks")
       << ": a check of the method beside the walks, which give the figure to quote.";
  else
    md << " The Markov chain is not run in this study; docs/metastability.md compares both methods.";
  md << " (`terrain/mfpt_a.csv`, `terrain/mfpt_b.csv`)\n\n";
  const StudyStage* stage = find_stage(r, "terrain");
  for (const char* st : {"a", "b"}) {
    const std::string stem = std::string("mfpt_") + st;
    const auto t = CsvTable::read(root / "terrain" / (stem + ".csv"));
    md << "State " << st << ", mean slope " << num(st[0] == 'a' ? r.options.slope_a : r.options.slope_b) << " rad:\n\n";
    const auto methods = t.distinct("method");
    const bool chain = std::find(methods.begin(), methods.end(), "chain") != methods.end();
    md << "| controller | sd [rad] | Monte Carlo MFPT [steps] [95% interval] | falls / walks | censored |"
       << (chain ? " chain MFPT [steps] |\n|---|---|---|---|---|---|\n" : "\n|---|---|---|---|---|\n");
    // One point per roughness, in the file's order; the controllers in the study's order.
    std::vector<StudyFindings::TerrainPoint> points;
    int compared = 0, below = 0;  // chain rows, and those below the Monte Carlo interval
    for (const auto& c : cs)
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (label_of(t.at(i, "controller")) != c.label || t.at(i, "method") != "monte-carlo") continue;
        const double sd = numd(t, i, "roughness");
        const long falls = std::lround(numd(t, i, "falls"));
        StudyFindings::Mfpt m{falls == 0 ? INFINITY : numd(t, i, "mfpt"), numd(t, i, "mfpt_lo"), numd(t, i, "mfpt_hi")};
        md << "| " << c.label << " | " << num(sd) << " | " << mfpt_text(m) << " | " << t.at(i, "falls") << " / "
           << t.at(i, "walks") << " | " << t.at(i, "censored") << " |";
        if (chain) {
          std::string c_text = "-";
          for (std::size_t j = 0; j < t.size(); ++j)
            if (t.at(j, "method") == "chain" && t.at(j, "controller") == t.at(i, "controller") && numd(t, j, "roughness") == sd)
              c_text = t.number(j, "mfpt") ? num(numd(t, j, "mfpt"), 4) : std::string("no fall"),
              ++compared, below += numd(t, j, "mfpt") < m.lo ? 1 : 0;  // NaN (no fall) is not below
          md << " " << c_text << " |";
        }
        md << "\n";
        auto at = std::find_if(points.begin(), points.end(), [&](const auto& p) { return p.sd == sd; });
        if (at == points.end()) at = points.insert(points.end(), StudyFindings::TerrainPoint{st, sd, {}});
        at->by_controller.emplace_back(c.label, m);
      }
    md << "\n";
    if (compared > 0)
      md << "The chain's MFPT lies below the Monte Carlo interval at " << below << " of " << compared << " points.\n\n";
    f.terrain.insert(f.terrain.end(), points.begin(), points.end());
    if (stage)
      for (const auto& fig : stage->figures)
        if (fig == "terrain/" + stem + ".png")
          md << "![MFPT over roughness, state " << st << "](" << fig << ")\n\n";
  }
}

}  // namespace saunter::app::detail
