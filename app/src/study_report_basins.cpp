#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "detail/study_report.hpp"

// Sections 2 and 3: the walks from the Table 3 states, the basins at both slopes and the basin
// size over slope.
namespace saunter::app::detail {
namespace fs = std::filesystem;

void section_walks(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f) {
  const fs::path root = r.options.out;
  md << "## 2. Seed Table 3 states a and b\n\n";
  md << "Walks of at most " << r.options.walk_steps << " steps from state a (slope " << num(r.options.slope_a)
     << ") and b (slope " << num(r.options.slope_b)
     << "); settled: the first step after which consecutive section states differ by less than 1e-6 (max norm).\n\n";
  md << "| state | controller | outcome | steps walked | effort (sum of integral u^2 dt) |\n|---|---|---|---|---|\n";
  for (const char* st : {"a", "b"})
    for (const auto& c : cs) {
      const auto t = CsvTable::read(root / "walks" / ("steps_" + std::string(st) + "_" + c.label + ".csv"));
      long walked = 0, settle = -1;
      std::string fall;
      double effort = 0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (t.at(i, "status") == "walked") ++walked;
        if (!t.at(i, "fall_reason").empty()) fall = t.at(i, "fall_reason") + " at step " + t.at(i, "step");
        effort += t.number(i, "effort").value_or(0);
        if (i > 0 && settle < 0 && t.at(i, "status") == "walked") {
          double d = 0;
          for (const char* c2 : {"theta1", "dtheta1", "dtheta2"}) d = std::max(d, std::fabs(numd(t, i, c2) - numd(t, i - 1, c2)));
          if (d < 1e-6) settle = static_cast<long>(numd(t, i, "step"));
        }
      }
      f.settle[std::string(st) + "/" + c.label] = settle;
      f.fell[std::string(st) + "/" + c.label] = !fall.empty();
      const std::string outcome = !fall.empty() ? "fell: " + fall
                                  : settle >= 0 ? "settled at step " + std::to_string(settle)
                                                : "walking, not settled";
      md << "| " << st << " | " << c.label << " | " << outcome << " | " << walked << " | " << num(effort) << " |\n";
    }
  md << "\n";
  if (const auto* s = find_stage(r, "walks")) md_figures(md, *s, "walk");
}

void section_basins(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f) {
  const fs::path root = r.options.out;
  md << "## 3. Basins of attraction at both slopes\n\n";
  md << "Direct maps on a " << r.options.basin_cells << " x " << r.options.basin_cells
     << " grid of the default box slice through state a and through state b, " << r.options.basin_steps
     << " steps per cell. The default box slice: theta1 x dtheta1 over the `basin` command's default box "
        "(the model's plausible section box), with dtheta2 at the value of the state it is taken through "
        "(here states a and b; in the basin size over slope below, the default state).\n\n";
  md << "| state (slope) | controller | cells | share per label | attractors | largest attractor (period, spectral radius, share) |\n"
        "|---|---|---|---|---|---|\n";
  for (const char* st : {"a", "b"})
    for (const auto& c : cs) {
      const std::string stem = "basin_" + std::string(st) + "_" + c.label;
      const auto t = CsvTable::read(root / "basins" / (stem + ".csv"));
      const auto a = CsvTable::read(root / "basins" / (stem + "_attractors.csv"));
      std::map<std::string, long> labels;
      for (std::size_t i = 0; i < t.size(); ++i) ++labels[t.at(i, "label")];
      std::string share;
      for (const auto& [k, n] : labels) share += (share.empty() ? "" : ", ") + k + " " + num(100.0 * n / t.size(), 3) + "%";
      f.basin_share[std::string(st) + "/" + c.label] = t.size() ? static_cast<double>(labels["converged"]) / t.size() : NAN;
      std::set<std::string> ids;
      std::optional<std::size_t> best;
      for (std::size_t i = 0; i < a.size(); ++i) {
        ids.insert(a.at(i, "attractor"));
        if (!best || numd(a, i, "fraction") > numd(a, *best, "fraction")) best = i;
      }
      md << "| " << st << " (" << num(st[0] == 'a' ? r.options.slope_a : r.options.slope_b) << ") | " << c.label << " | "
         << t.size() << " | " << share << " | " << ids.size() << " | ";
      if (best)
        md << a.at(*best, "period") << ", " << num(numd(a, *best, "spectral_radius")) << ", "
           << num(100 * numd(a, *best, "fraction"), 3) << "%";
      else
        md << "-";
      md << " |\n";
    }
  md << "\n";
  if (const auto* s = find_stage(r, "basins")) md_figures(md, *s, "basin");
}

void section_sweep(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f) {
  const fs::path root = r.options.out;
  const StudyOptions& o = r.options;
  md << "### Basin size over slope\n\n";
  md << "Direct basin maps of each controller on a " << o.sweep_cells << " x " << o.sweep_cells
     << " grid of the default box slice through the default state at " << o.sweep_slopes
     << " slopes in [" << num(o.sweep_slope_min) << ", " << num(o.sweep_slope_max) << "] rad, " << o.sweep_steps
     << " steps per cell (`basin_sweep/sweep_<controller>.csv`): the share of the slice that converges to an "
        "attractor.\n\n";
  std::vector<std::string> slopes;  // as written, in order
  std::map<std::string, std::map<std::string, double>> share;  // controller -> slope -> converged share
  std::map<std::string, std::map<std::string, long>> attractors;
  for (const auto& c : cs) {
    const auto t = CsvTable::read(root / "basin_sweep" / ("sweep_" + c.label + ".csv"));
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string s = t.at(i, "slope");
      if (std::find(slopes.begin(), slopes.end(), s) == slopes.end()) slopes.push_back(s);
      auto& x = share[c.label][s];
      if (t.at(i, "outcome") == "converged") x += numd(t, i, "fraction"), ++attractors[c.label][s];
    }
    std::vector<double> v;
    double lo = NAN, hi = NAN;
    for (const auto& [s, x] : share[c.label]) {
      v.push_back(x);
      const double sl = std::stod(s);
      if (x > 0) lo = std::isnan(lo) ? sl : std::min(lo, sl), hi = std::isnan(hi) ? sl : std::max(hi, sl);
    }
    double mean = 0;
    for (double x : v) mean += x;
    f.sweep_mean[c.label] = v.empty() ? NAN : mean / v.size();
    if (!std::isnan(lo)) f.sweep_range[c.label] = {lo, hi};
  }
  std::sort(slopes.begin(), slopes.end(), [](const std::string& a, const std::string& b) { return std::stod(a) < std::stod(b); });
  md << "| slope [rad] |";
  for (const auto& c : cs) md << " " << c.label << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < cs.size(); ++k) md << "---|";
  md << "\n";
  for (const auto& s : slopes) {
    md << "| " << num(std::stod(s), 4) << " |";
    for (const auto& c : cs) {
      const auto it = share[c.label].find(s);
      md << " " << (it == share[c.label].end() ? std::string("-") : num(100 * it->second, 3) + "%");
      const long n = attractors[c.label][s];
      if (n > 1) md << " (" << n << " attractors)";
      md << " |";
    }
    md << "\n";
  }
  md << "| mean |";
  for (const auto& c : cs) md << " " << num(100 * f.sweep_mean[c.label], 3) << "% |";
  md << "\n\n";
  if (const auto* s = find_stage(r, "basin_sweep")) md_figures(md, *s, "basin size over slope");
}

}  // namespace saunter::app::detail
