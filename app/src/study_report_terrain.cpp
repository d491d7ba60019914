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
        "starts on the passive period-1 gait at the mean slope. **Method: Monte Carlo** (the metastability job, "
        "`--method mc`), for every figure and number of this section: "
     << r.options.terrain_walks << " walks per controller, slope and sd, each until it falls or reaches "
     << r.options.terrain_max_steps << " steps (then censored); the MFPT is the steps walked over the falls, with "
        "the 95% Clopper-Pearson interval inverted. The Markov chain is not run: on the arc-foot's 3-D section it "
        "falls short of the Monte Carlo figure at the meshes a direct LU allows (docs/metastability.md). "
        "(`terrain/mfpt_a.csv`, `terrain/mfpt_b.csv`)\n\n";
  const StudyStage* stage = find_stage(r, "terrain");
  for (const char* st : {"a", "b"}) {
    const std::string stem = std::string("mfpt_") + st;
    const auto t = CsvTable::read(root / "terrain" / (stem + ".csv"));
    md << "State " << st << ", mean slope " << num(st[0] == 'a' ? r.options.slope_a : r.options.slope_b) << " rad:\n\n";
    md << "| controller | sd [rad] | MFPT [steps] [95% interval] | falls / walks | censored |\n|---|---|---|---|---|\n";
    // One point per roughness, in the file's order; the controllers in the study's order.
    std::vector<StudyFindings::TerrainPoint> points;
    for (const auto& c : cs)
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (label_of(t.at(i, "controller")) != c.label || t.at(i, "method") != "monte-carlo") continue;
        const double sd = numd(t, i, "roughness");
        const long falls = std::lround(numd(t, i, "falls"));
        StudyFindings::Mfpt m{falls == 0 ? INFINITY : numd(t, i, "mfpt"), numd(t, i, "mfpt_lo"), numd(t, i, "mfpt_hi")};
        md << "| " << c.label << " | " << num(sd) << " | " << mfpt_text(m) << " | " << t.at(i, "falls") << " / "
           << t.at(i, "walks") << " | " << t.at(i, "censored") << " |\n";
        auto at = std::find_if(points.begin(), points.end(), [&](const auto& p) { return p.sd == sd; });
        if (at == points.end()) at = points.insert(points.end(), StudyFindings::TerrainPoint{st, sd, {}});
        at->by_controller.emplace_back(c.label, m);
      }
    md << "\n";
    f.terrain.insert(f.terrain.end(), points.begin(), points.end());
    if (stage)
      for (const auto& fig : stage->figures)
        if (fig == "terrain/" + stem + ".png")
          md << "![MFPT over roughness, state " << st << " (Monte Carlo)](" << fig << ")\n\n";
  }
}

}  // namespace saunter::app::detail
