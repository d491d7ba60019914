// Figures of design maps (issue 28): the bifurcation curves in the plane of the second parameter
// and the slope, their codimension-two points, and the stability chart (the stable slope interval
// of the period-1 gait over the parameter, shaded).
#include <algorithm>
#include <sstream>

#include "figures.hpp"
#include "gnuplot_script.hpp"

namespace saunter::app::detail {

namespace {

// One colour per curve type, the same in every design figure (Okabe-Ito).
std::string type_colour(const std::string& type) {
  if (type == "period_doubling") return "#D55E00";
  if (type == "fold") return "#0072B2";
  if (type == "torus") return "#009E73";
  return "#000000";
}

// "r" or the relation ("r,l2:-1,l1:-1") meta.json records, for the x axis.
std::string parameter_label(const FigureRequest& r) {
  const nlohmann::json& m = r.data.meta;
  if (m.contains("direction") && m["direction"].is_string()) return m["direction"].get<std::string>();
  if (m.contains("parameter") && m["parameter"].is_string()) return m["parameter"].get<std::string>();
  return "parameter";
}

std::string axes(const FigureRequest& r) {
  return "set xlabel " + gp_str("model parameter " + parameter_label(r)) + "\nset ylabel " + gp_str("slope [rad]") +
         "\nset offsets graph 0.02, graph 0.02, graph 0.04, graph 0.04\n";
}

}  // namespace

Figure design_curves_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"curve", "type", "slope", "parameter"}) require_column(d, c, r.kind);
  const auto by_curve = gp_row_selectors(d.table, "curve");
  Figure f;
  std::ostringstream s;
  s << title_line(r, "bifurcation curves of the gait over slope and " + parameter_label(r));
  s << axes(r);
  // One line per curve (its points are in arclength order), coloured by its type; the type is
  // named once in the key.
  std::vector<std::string> clauses, named;
  for (const std::string& id : d.table.distinct("curve")) {
    std::string type;
    for (std::size_t i = 0; i < d.table.size(); ++i)
      if (d.table.at(i, "curve") == id) { type = d.table.at(i, "type"); break; }
    const bool first = std::find(named.begin(), named.end(), type) == named.end();
    if (first) named.push_back(type);
    clauses.push_back(d.var + " using (" + gp_col("parameter") + "):(" + by_curve.at(id) + " ? " + gp_col("slope") +
                      " : NaN) with lines lw 2 lc rgb " + gp_str(type_colour(type)) +
                      (first ? " title " + gp_str(type) : " notitle"));
  }
  s << plot_with_key_below(clauses);
  f.body = s.str();
  return f;
}

Figure design_codim2_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"type", "curve", "slope", "parameter"}) require_column(d, c, r.kind);
  const auto by_type = gp_row_selectors(d.table, "type");
  const char* palette[] = {"#CC79A7", "#0072B2", "#D55E00", "#009E73", "#E69F00", "#56B4E9", "#000000"};
  Figure f;
  std::ostringstream s;
  s << title_line(r, "codimension-two points over slope and " + parameter_label(r));
  s << axes(r);
  std::vector<std::string> clauses;
  std::size_t k = 0;
  for (const std::string& type : d.table.distinct("type"))
    clauses.push_back(d.var + " using (" + gp_col("parameter") + "):(" + by_type.at(type) + " ? " + gp_col("slope") +
                      " : NaN) with points pt 7 ps 2 lc rgb " + gp_str(palette[k++ % 7]) + " title " + gp_str(type));
  s << plot_with_key_below(clauses);
  f.body = s.str();
  return f;
}

Figure design_chart_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"parameter", "stable_min", "stable_max"}) require_column(d, c, r.kind);
  Figure f;
  std::ostringstream s;
  s << title_line(r, "stable slopes of the period-1 gait over " + parameter_label(r));
  s << axes(r) << "set style fill transparent solid 0.35 noborder\n";
  s << plot_with_key_below({d.var + " using (" + gp_col("parameter") + "):(" + gp_col("stable_min") + "):(" +
                         gp_col("stable_max") + ") with filledcurves lc rgb '#56B4E9' title 'stable'",
                     d.var + " using (" + gp_col("parameter") + "):(" + gp_col("stable_max") +
                         ") with linespoints lw 2 pt 7 lc rgb '#0072B2' title 'largest stable slope'",
                     d.var + " using (" + gp_col("parameter") + "):(" + gp_col("stable_min") +
                         ") with linespoints lw 2 pt 6 lc rgb '#0072B2' dt 2 title 'smallest stable slope'"});
  f.note = "an end of the interval at the map's slope range (slope_min, slope_max) is that range's end, not a bifurcation";
  f.body = s.str();
  return f;
}

}  // namespace saunter::app::detail
