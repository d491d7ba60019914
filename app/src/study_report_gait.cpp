#include <algorithm>
#include <filesystem>
#include <map>

#include "detail/study_report.hpp"

// Section 1: the passive gait's continuation over slope, its multipliers and special points, and
// the orbit diagram.
namespace saunter::app::detail {
namespace fs = std::filesystem;
namespace {

// One row per branch: its slope range and the slope intervals where it is stable.
void gait_branch_rows(std::ostream& md, const CsvTable& br, StudyFindings& f) {
  md << "| branch | period | slope range [rad] | points | stable for slope in |\n|---|---|---|---|---|\n";
  for (const auto& b : br.distinct("branch")) {
    double lo = INFINITY, hi = -INFINITY;
    long n = 0;
    std::string period, stable;
    double run_lo = NAN;  // start of the current stable run (NaN: none)
    double prev = NAN;
    for (std::size_t i = 0; i < br.size(); ++i) {
      if (br.at(i, "branch") != b) continue;
      const double s = numd(br, i, "slope");
      lo = std::min(lo, s), hi = std::max(hi, s), ++n;
      period = br.at(i, "period");
      const bool st = br.at(i, "stable") == "true";
      if (st && std::isnan(run_lo)) run_lo = s;
      if (!st && !std::isnan(run_lo)) {
        if (!stable.empty()) stable += ", ";
        stable += interval(run_lo, prev, 5), run_lo = NAN;
      }
      prev = s;
    }
    if (!std::isnan(run_lo)) {
      if (!stable.empty()) stable += ", ";
      stable += interval(run_lo, prev, 5);
    }
    if (b == "1") {
      // The same runs again, kept as numbers for the claims table.
      double lo1 = NAN, pv = NAN;
      for (std::size_t i = 0; i < br.size(); ++i) {
        if (br.at(i, "branch") != b) continue;
        const double x = numd(br, i, "slope");
        const bool st = br.at(i, "stable") == "true";
        if (st && std::isnan(lo1)) lo1 = x;
        if (!st && !std::isnan(lo1)) f.passive_stable.emplace_back(lo1, pv), lo1 = NAN;
        pv = x;
      }
      if (!std::isnan(lo1)) f.passive_stable.emplace_back(lo1, pv);
    }
    md << "| " << b << " | " << period << " | " << num(lo, 5) << " .. " << num(hi, 5) << " | " << n << " | "
       << (stable.empty() ? "nowhere" : stable) << " |\n";
  }
}

void gait_multipliers(std::ostream& md, const CsvTable& br) {
  // Floquet multipliers along the period-1 branch at a few evenly spaced points.
  std::vector<std::size_t> p1;
  for (std::size_t i = 0; i < br.size(); ++i)
    if (br.at(i, "branch") == "1") p1.push_back(i);
  if (!p1.empty()) {
    md << "\nFloquet multipliers of the period-1 gait along its branch:\n\n";
    md << "| slope [rad] | theta1 | step period [s] | spectral radius | multipliers |\n|---|---|---|---|---|\n";
    const std::size_t k = std::min<std::size_t>(6, p1.size());
    for (std::size_t j = 0; j < k; ++j) {
      const std::size_t i = p1[k == 1 ? 0 : j * (p1.size() - 1) / (k - 1)];
      std::string mult;
      for (int m = 1; br.has("mult_re_" + std::to_string(m)); ++m) {
        const double re = numd(br, i, "mult_re_" + std::to_string(m)), im = numd(br, i, "mult_im_" + std::to_string(m));
        if (m > 1) mult += ", ";
        mult += num(re, 3);
        if (im == 0) continue;
        if (im > 0) mult += "+";
        mult += num(im, 3);
        mult += "i";
      }
      md << "| " << num(numd(br, i, "slope"), 5) << " | " << num(numd(br, i, "theta1")) << " | "
         << num(numd(br, i, "gait_period")) << " | " << num(numd(br, i, "spectral_radius")) << " | " << mult << " |\n";
    }
  }
}

void gait_special_points(std::ostream& md, const CsvTable& sp) {
  md << "\nSpecial points:\n\n";
  if (sp.size() == 0) md << "none found on the interval.\n";
  else md << "| type | branch | period | slope [rad] | spectral radius | note |\n|---|---|---|---|---|---|\n";
  std::vector<double> pd;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    md << "| " << sp.at(i, "type") << " | " << sp.at(i, "branch") << " | " << sp.at(i, "period") << " | "
       << num(numd(sp, i, "slope"), 8) << " | " << num(numd(sp, i, "spectral_radius"), 6) << " | " << sp.at(i, "note")
       << " |\n";
    if (sp.at(i, "type") == "period_doubling") pd.push_back(numd(sp, i, "slope"));
  }
  std::sort(pd.begin(), pd.end());
  md << "\nPeriod-doubling cascade: " << pd.size() << " doublings";
  if (!pd.empty()) {
    md << " at slopes";
    for (double s : pd) md << " " << num(s, 8);
  }
  md << ".";
  if (pd.size() >= 3) {
    md << " Feigenbaum ratios (s[k+1] - s[k]) / (s[k+2] - s[k+1]):";
    for (std::size_t k = 0; k + 2 < pd.size(); ++k) md << " " << num((pd[k + 1] - pd[k]) / (pd[k + 2] - pd[k + 1]), 5);
    md << " (the universal constant: 4.6692).";
  } else {
    md << " Fewer than three doublings: no Feigenbaum ratio.";
  }
  md << "\n\n";
}

void orbit_diagram(std::ostream& md, const StudyResult& r, StudyFindings& f) {
  const fs::path root = r.options.out;
  const auto os = CsvTable::read(root / "orbit/orbit_summary.csv");
  md << "### Orbit diagram and Lyapunov exponent\n\n";
  md << "Final states over " << os.size() << " slopes (`orbit/orbit.csv`, `orbit/orbit_summary.csv`).\n\n";
  std::map<std::string, long> regimes;
  double last_walk = NAN, first_fall = NAN, max_lyap = -INFINITY, max_lyap_slope = NAN;
  long max_period = 0;
  for (std::size_t i = 0; i < os.size(); ++i) {
    const double s = numd(os, i, "slope");
    const bool walked = os.at(i, "status") == "walked";
    ++regimes[walked ? os.at(i, "regime") : "fell (" + os.at(i, "fall_reason") + ")"];
    if (walked) {
      last_walk = std::isnan(last_walk) ? s : std::max(last_walk, s);
      const double l = numd(os, i, "lyapunov");
      if (std::isfinite(l) && l > max_lyap) max_lyap = l, max_lyap_slope = s;
      // An unsettled slope has no period estimate (an empty field, NaN): it sets no period.
      const double period = numd(os, i, "period_estimate");
      if (std::isfinite(period)) max_period = std::max(max_period, std::lround(period));
    } else if (std::isnan(first_fall) && !std::isnan(last_walk)) {
      first_fall = s;
    }
  }
  md << "| outcome | slopes |\n|---|---|\n";
  for (const auto& [k, n] : regimes) md << "| " << k << " | " << n << " |\n";
  f.last_walk = last_walk;
  md << "\nThe end of walking: the highest slope that walks is " << num(last_walk, 5) << " rad";
  if (!std::isnan(first_fall)) md << "; the first fall above walking slopes is at " << num(first_fall, 5) << " rad";
  md << ". Longest period recorded: " << max_period << "; largest Lyapunov exponent " << num(max_lyap, 4) << " at slope "
     << num(max_lyap_slope, 5) << " rad" << (max_lyap > 0 ? " (chaotic)" : " (negative: no chaos on this grid)")
     << ".\n\n";
  if (const auto* s = find_stage(r, "orbit")) md_figures(md, *s, "orbit diagram");
}

}  // namespace

void section_gait(std::ostream& md, const StudyResult& r, StudyFindings& f) {
  const fs::path root = r.options.out;
  md << "## 1. The passive gait over slope\n\n";
  const auto br = CsvTable::read(root / "continuation/branches.csv");
  const auto sp = CsvTable::read(root / "continuation/special_points.csv");
  md << "Pseudo-arclength continuation of the passive period-1 gait over slope " << num(r.options.slope_min) << " .. "
     << num(r.options.slope_max) << " rad, switching branches at period doublings up to period "
     << r.options.max_period << " (`continuation/branches.csv`, `continuation/special_points.csv`).\n\n";
  gait_branch_rows(md, br, f);
  gait_multipliers(md, br);
  gait_special_points(md, sp);
  if (const auto* s = find_stage(r, "continuation")) md_figures(md, *s, "continuation branches");
  orbit_diagram(md, r, f);
}

}  // namespace saunter::app::detail
