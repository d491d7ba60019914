#include <algorithm>
#include <filesystem>
#include <map>

#include "detail/study_report.hpp"

// Section 4: the closed-loop comparison over slope.
namespace saunter::app::detail {
namespace fs = std::filesystem;

void section_compare(std::ostream& md, const StudyResult& r, StudyFindings& f) {
  const fs::path root = r.options.out;
  const auto t = CsvTable::read(root / "compare/compare.csv");
  md << "## 4. Closed-loop stability over slope\n\n";
  md << "Each controller's period-1 gait on " << r.options.compare_slopes << " slopes in [" << num(r.options.compare_slope_min)
     << ", " << num(r.options.compare_slope_max) << "] (`compare/compare.csv`). Basin share: the share of the gait neighbourhood slice whose cells "
        "converge to the controller's own gait, on a "
     << r.options.compare_basin_cells << " x " << r.options.compare_basin_cells
     << " grid. The gait neighbourhood slice (not the default box slice of section 3): theta1 x dtheta1 within "
        "+-40% of the passive period-1 gait at that slope, with dtheta2 at the passive gait's value; the same "
        "for every controller at a slope.\n\n";
  md << "| controller | slope | assessment | spectral radius | basin share | from a | from b | walk u rms [N m] |\n"
        "|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, std::pair<double, double>> range;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string c = t.at(i, "controller");
    const double s = numd(t, i, "slope");
    auto outcome = [&](const char* x) {
      return t.at(i, std::string("outcome_") + x) + (t.at(i, std::string("steps_") + x) == "-1" ? "" : " " + t.at(i, std::string("steps_") + x));
    };
    md << "| " << (c.rfind("policy:", 0) == 0 ? "policy" : c) << " | " << num(s) << " | " << t.at(i, "assessment") << " | "
       << num(numd(t, i, "spectral_radius")) << " | " << num(numd(t, i, "basin_fraction"), 3) << " | " << outcome("a")
       << " | " << outcome("b") << " | " << num(numd(t, i, "walk_u_rms")) << " |\n";
    if (t.at(i, "assessment") == "stable") {
      auto [it, fresh] = range.try_emplace(c, s, s);
      if (!fresh) it->second = {std::min(it->second.first, s), std::max(it->second.second, s)};
    }
  }
  md << "\nStable slope range on the grid (a stable gait with a non-empty basin in the gait neighbourhood slice):\n\n";
  for (const auto& c : t.distinct("controller")) {
    const auto it = range.find(c);
    md << "- " << label_of(c) << ": "
       << (it == range.end() ? "none" : interval(it->second.first, it->second.second) + " rad") << "\n";
    if (it != range.end()) f.stable_range[label_of(c)] = it->second;
  }
  md << "\n";
  if (const auto* s = find_stage(r, "compare")) md_figures(md, *s, "comparison");
}

}  // namespace saunter::app::detail
