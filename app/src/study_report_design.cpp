#include <algorithm>
#include <cmath>
#include <filesystem>

#include "detail/study_report.hpp"
#include "saunter/io/model_file.hpp"

// Section 8: the passive period-1 gait's stable slopes over a design parameter (the design stage).
namespace saunter::app::detail {
namespace fs = std::filesystem;
namespace {

// The PD normal-form coefficient at the curve point nearest each chart value a period doubling
// bounds: its sign says whether the walker, past the boundary, settles into a stable period-2 gait
// (supercritical) or leaves the gait at once (subcritical).
void criticality(std::ostream& md, const CsvTable& chart, const CsvTable& curves, const std::string& stem) {
  int super = 0, sub = 0;
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < chart.size(); ++i) {
    if (chart.at(i, "bound") != "period_doubling") continue;
    const double at = numd(chart, i, "parameter"), slope = numd(chart, i, "stable_max");
    const std::string id = chart.at(i, "curve");
    std::size_t best = curves.size();
    double dist = INFINITY;
    for (std::size_t j = 0; j < curves.size(); ++j) {
      if (curves.at(j, "curve") != id) continue;
      const double d = std::hypot(numd(curves, j, "parameter") - at, numd(curves, j, "slope") - slope);
      if (d < dist) dist = d, best = j;
    }
    if (best == curves.size() || !curves.number(best, "pd_coefficient")) continue;
    const double c = numd(curves, best, "pd_coefficient");
    (c > 0 ? super : sub) += 1;
    lo = std::min(lo, c), hi = std::max(hi, c);
  }
  if (super + sub == 0) return;
  md << "Where a period doubling bounds the chart (" << super + sub << " of its values), its normal-form coefficient c, "
     << "at the nearest curve point, runs from " << num(lo) << " to " << num(hi) << ": ";
  if (sub == 0)
    md << "supercritical at every one, so past the boundary the walker settles into a stable period-2 (limping) gait "
          "instead of falling at once.";
  else if (super == 0)
    md << "subcritical at every one, so past the boundary the walker leaves the gait at once, with no stable "
          "period-2 gait to settle into.";
  else
    md << "supercritical at " << super << " and subcritical at " << sub
       << " (a generalised period doubling lies between; see the codimension-two points).";
  md << " (Column `pd_coefficient` of `design/" << stem << "_curves.csv`; docs/design.md.)\n\n";
}

// One model's map: the stability chart at a few parameter values, its widest interval, the
// codimension-two points, and the figures.
void design_map_part(std::ostream& md, const StudyResult& r, const std::string& stem, const std::string& symbol) {
  const fs::path dir = fs::path(r.options.out) / "design";
  const auto chart = CsvTable::read(dir / (stem + "_chart.csv"));
  const auto codim2 = CsvTable::read(dir / (stem + "_codim2.csv"));
  md << "| " << symbol << " | stable slopes [rad] | width [rad] | bounded above by |\n|---|---|---|---|\n";
  // Six rows evenly over the chart (its first and last among them); then the widest.
  const std::size_t n = chart.size(), rows = std::min<std::size_t>(n, 6);
  std::size_t widest = n;
  for (std::size_t i = 0; i < n; ++i)
    if (chart.number(i, "width") && (widest == n || numd(chart, i, "width") > numd(chart, widest, "width"))) widest = i;
  for (std::size_t k = 0; k < rows; ++k) {
    const std::size_t i = rows == 1 ? 0 : k * (n - 1) / (rows - 1);
    if (!chart.number(i, "width")) {
      md << "| " << num(numd(chart, i, "parameter")) << " | none | - | - |\n";
      continue;
    }
    md << "| " << num(numd(chart, i, "parameter")) << " | " << interval(numd(chart, i, "stable_min"), numd(chart, i, "stable_max"))
       << " | " << num(numd(chart, i, "width")) << " | " << chart.at(i, "bound") << " |\n";
  }
  md << "\n";
  if (widest < n)
    md << "The widest stable interval over the " << n << " values of the chart: " << num(numd(chart, widest, "width"))
       << " rad at " << symbol << " = " << num(numd(chart, widest, "parameter")) << ", "
       << interval(numd(chart, widest, "stable_min"), numd(chart, widest, "stable_max")) << ", bounded above by a "
       << chart.at(widest, "bound") << ".";
  else
    md << "The period-1 gait is stable nowhere in the chart's range.";
  md << " (`design/" << stem << "_chart.csv`; the lower end is the map's lowest slope wherever the gait is stable there.)\n\n";
  criticality(md, chart, CsvTable::read(dir / (stem + "_curves.csv")), stem);
  if (codim2.size() == 0) {
    md << "No codimension-two point was met on the curves.\n\n";
  } else {
    md << "| codimension-two point | curve | slope [rad] | " << symbol << " |\n|---|---|---|---|\n";
    for (std::size_t i = 0; i < codim2.size(); ++i)
      md << "| " << codim2.at(i, "type") << " | " << codim2.at(i, "curve") << " | " << num(numd(codim2, i, "slope")) << " | "
         << num(numd(codim2, i, "parameter")) << " |\n";
    md << "\n";
  }
  if (const StudyStage* stage = find_stage(r, "design"))
    for (const auto& fig : stage->figures)
      if (fig.rfind("design/" + stem + "_", 0) == 0) md << "![" << stem << " design map](" << fig << ")\n\n";
}

}  // namespace

void section_design(std::ostream& md, const StudyResult& r) {
  const StudyOptions& o = r.options;
  md << "## 8. Design\n\n";
  md << "Beyond the paper: which design gives the widest range of slopes with a stable passive gait. `saunter "
        "design-map` (docs/design.md) continues the period-doubling, fold and torus points of the passive period-1 "
        "gait into curves in the plane of the slope and a model parameter, marks their codimension-two points, and "
        "reads the stable slope interval at each parameter value from the curves (the stability chart). Only the "
        "curves followed bound the chart: those started from the special points `continue` finds at the start values.\n\n";
  md << "### The arc-foot walker over its foot radius\n\n";
  md << "The foot radius r from " << num(o.design_r_min) << " to " << num(o.design_r_max)
     << " with the leg length held at 1 (l2 = 1 - r, l1 = l2 - c), the other parameters as Table 1; slopes 0.05 to "
        "0.3 rad; curves started at r = ";
  for (std::size_t i = 0; i < o.design_r_starts.size(); ++i) md << (i ? ", " : "") << num(o.design_r_starts[i]);
  md << ".\n\n";
  design_map_part(md, r, "arc_foot", "r");
  md << "### The compass gait over its mass ratio\n\n";
  const auto cg = make_model("compass-gait")->parameters_json();
  const double m1 = cg.at("m1").get<double>();
  md << "The hip mass m2 from " << num(o.design_m2_min) << " to " << num(o.design_m2_max) << " with the leg mass m1 = "
     << num(m1) << " (the mass ratio m2/m1 from " << num(o.design_m2_min / m1) << " to " << num(o.design_m2_max / m1)
     << "), the other parameters the model's own, the model's default slope range; curves started at its own m2 = "
     << num(cg.at("m2").get<double>()) << ".\n\n";
  design_map_part(md, r, "compass_gait", "m2");
}

}  // namespace saunter::app::detail
