#include "figures.hpp"

#include <algorithm>
#include <regex>
#include <stdexcept>

#include "gnuplot_script.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app::detail {

const std::vector<std::string>& figure_kinds() {
  static const std::vector<std::string> k{"steps",           "trajectory",     "fixed_points",     "branches",
                                          "special_points",  "orbit_diagram",  "orbit_summary",    "basin_cells",
                                          "basin_attractors", "basin_sweep",   "comparison",       "evaluation",
                                          "learning_curve",  "study_curves",   "study_summary",
                                          "study_statistics", "study_profiles", "study_curve_statistics",
                                          "mfpt",            "quasi_stationary_distribution",
                                          "design_map_curves", "design_map_codim2", "design_map_chart"};
  return k;
}

std::vector<Companion> figure_companions(const std::string& kind) {
  if (kind == "orbit_diagram") return {{"orbit_summary", "summary", "summaryfile"}};
  if (kind == "branches") return {{"special_points", "special", "specialfile"}};
  if (kind == "special_points") return {{"branches", "out", "branchfile"}};
  if (kind == "basin_cells") return {{"basin_attractors", "attractor_csv", "attractorfile"}};
  return {};
}

Figure make_figure(const FigureRequest& r) {
  const std::string& k = r.kind;
  if (k == "steps") return steps_figure(r);
  if (k == "trajectory") return trajectory_figure(r);
  if (k == "fixed_points") return fixed_points_figure(r);
  if (k == "branches" || k == "special_points") return branches_figure(r);
  if (k == "orbit_diagram") return orbit_diagram_figure(r);
  if (k == "orbit_summary") return orbit_summary_figure(r);
  if (k == "basin_cells") return basin_cells_figure(r);
  if (k == "basin_attractors") return basin_attractors_figure(r);
  if (k == "basin_sweep") return basin_sweep_figure(r);
  if (k == "comparison") return comparison_figure(r);
  if (k == "evaluation") return evaluation_figure(r);
  if (k == "learning_curve") return learning_curve_figure(r);
  if (k == "study_curves") return study_curves_figure(r);
  if (k == "study_summary") return study_summary_figure(r);
  if (k == "study_statistics") return study_statistics_figure(r);
  if (k == "study_profiles") return study_profiles_figure(r);
  if (k == "study_curve_statistics") return study_curve_statistics_figure(r);
  if (k == "mfpt") return mfpt_figure(r);
  if (k == "quasi_stationary_distribution") return qsd_figure(r);
  if (k == "design_map_curves") return design_curves_figure(r);
  if (k == "design_map_codim2") return design_codim2_figure(r);
  if (k == "design_map_chart") return design_chart_figure(r);
  throw std::logic_error("make_figure: no figure for kind " + k);
}

std::vector<std::string> section_columns(const CsvTable& t) {
  static const std::vector<std::string> known{"theta1", "dtheta1", "dtheta2", "theta", "dtheta", "omega"};
  std::vector<std::string> out;
  for (const auto& h : t.header())
    if (std::find(known.begin(), known.end(), h) != known.end()) out.push_back(h);
  return out;
}

void require_column(const FigureData& d, const std::string& column, const std::string& kind) {
  if (!d.table.has(column))
    throw std::invalid_argument(d.ref + ": has no column '" + column + "', which a " + kind + " figure needs");
}

std::string subject(const FigureRequest& r) {
  std::string s = r.model;
  if (!r.controller.empty()) s += (s.empty() ? "" : ", ") + r.controller;
  return s;
}

std::string figure_title(const FigureRequest& r, const std::string& what) {
  const std::string s = subject(r);
  if (s.empty()) return what;
  return s + (s.size() + what.size() > 70 ? "\n" : ": ") + what;
}

std::string title_line(const FigureRequest& r, const std::string& what) {
  // A label centred on the canvas, not 'set title' (centred on the plot, which a key outside shifts).
  const std::string t = figure_title(r, what);
  return "set label 1 " + gp_str(t) + " at screen 0.5, screen 0.99 center front offset 0,-1\nset tmargin " +
         (t.find('\n') == std::string::npos ? "3" : "4.5") + "\n";
}

std::string slope_xrange(const nlohmann::json& meta, double pad) {
  const auto number = [&](const char* k) { return meta.contains(k) && meta[k].is_number(); };
  if (!number("slope_min") || !number("slope_max")) return "set autoscale x\n";
  const double lo = meta["slope_min"].get<double>(), hi = meta["slope_max"].get<double>();
  if (!(lo < hi)) return "set autoscale x\n";
  return "set xrange [" + gp_num(lo - pad * (hi - lo)) + ":" + gp_num(hi + pad * (hi - lo)) + "]\n";
}

std::string plot_command(const std::vector<std::string>& clauses) {
  if (clauses.empty()) return "plot NaN notitle\n";
  std::string s = "plot ";
  for (std::size_t i = 0; i < clauses.size(); ++i) s += (i ? ", \\\n     " : "") + clauses[i];
  return s + "\n";
}

namespace {

std::size_t display_chars(const std::string& s) {  // characters, not bytes (θ, ρ, ₁ take two)
  return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

}  // namespace

std::string plot_with_key_below(const std::vector<std::string>& clauses) {
  static const std::regex title(R"( title '((?:[^']|'')*)')");
  std::size_t entries = 0, widest = 0;
  for (const auto& c : clauses)
    if (std::smatch m; std::regex_search(c, m, title)) ++entries, widest = std::max(widest, display_chars(m[1].str()));
  // Entries per row on the default canvas (820 px, about 8.6 px a character plus the line sample).
  const auto per_row = std::max<std::size_t>(1, static_cast<std::size_t>(760.0 / (8.6 * static_cast<double>(widest) + 90.0)));
  const std::size_t rows = entries == 0 ? 0 : (entries + per_row - 1) / per_row;
  return "set key outside bottom center horizontal\nset bmargin " + std::to_string(4 + rows) + "\n" +
         plot_command(clauses);
}

std::string stacked_panels(const FigureRequest& r, int rows, const std::string& what,
                           const std::vector<std::string>& keys, double left, double canvas) {
  std::size_t key_chars = 0;
  for (const auto& k : keys) key_chars = std::max(key_chars, display_chars(k));
  // The key's width at 13 pt type: about 8.6 px a character plus the sample.
  const double right =
      key_chars == 0 ? 0.95 : std::clamp(0.96 - (8.6 * static_cast<double>(key_chars) + 75.0) / canvas, 0.45, 0.8);
  return "set multiplot layout " + std::to_string(rows) + ",1 title " + gp_str(figure_title(r, what)) +
         "\nset lmargin at screen " + format_g(left, 3) + "\nset rmargin at screen " + format_g(right, 3) + "\n";
}

}  // namespace saunter::app::detail
