// Figures over slope of one gait family: final-state (orbit) diagrams, their summaries, branches.
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "figures.hpp"
#include "gnuplot_script.hpp"
#include "plot_style.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app::detail {
namespace {

using namespace okabe_ito;

// The Lyapunov panel: λ over slope from `d` (a summary, or a diagram that has the column), zero marked.
std::string lyapunov_panel(const FigureRequest& r, const FigureData& d) {
  std::ostringstream s;
  s << "\n# largest Lyapunov exponent (below zero: the orbit attracts)\n";
  s << "set xlabel " << gp_str(axis_label("slope", r.model)) << "\n";
  s << "set ylabel " << gp_str(axis_label("lyapunov", r.model)) << "\n";
  s << "unset logscale y\nset ytics autofreq\nset key outside right top\n";
  s << "set autoscale y   # stats keeps to the current y range\n";
  s << "stats " << d.var << " using (" << gp_col("lyapunov") << ") nooutput\n";
  s << "l_lo = STATS_min < 0 ? STATS_min : 0; l_hi = STATS_max > 0 ? STATS_max : 0\n";
  s << "l_pad = l_hi > l_lo ? 0.08 * (l_hi - l_lo) : 0.1\n";
  s << "set yrange [l_lo - l_pad : l_hi + l_pad]\n";
  s << "plot " << d.var << " using (" << gp_col("slope") << "):(" << gp_col("lyapunov")
    << ") smooth unique with linespoints pt 7 ps 0.6 lw 2 lc rgb " << gp_str(blue) << " title 'λ', \\\n"
    << "     0 with lines dt 2 lw 1.5 lc rgb " << gp_str(black) << " title 'λ = 0'\n";
  return s.str();
}

// gnuplot function colouring a period as its figure colour.
std::string period_colour_function(const std::set<long>& periods) {
  std::string f = "period_colour(p) = ";
  for (long p : periods) f += "p == " + std::to_string(p) + " ? " + std::to_string(rgb_value(period_colour(p))) + " : ";
  return f + std::to_string(rgb_value(black)) + "\n";
}

}  // namespace

Figure orbit_diagram_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  require_column(d, "slope", r.kind);
  const std::vector<std::string> coords = section_columns(d.table);
  if (coords.empty()) throw std::invalid_argument(d.ref + ": has no section-state columns (theta1, theta, omega, ...)");
  const std::string y = coords[0];
  // The Lyapunov exponent: a column of the diagram itself, or the summary written beside it.
  const FigureData* lyap = nullptr;
  if (d.table.any_number("lyapunov")) lyap = &d;
  else if (auto it = r.beside.find("orbit_summary"); it != r.beside.end() && it->second.table.any_number("lyapunov"))
    lyap = &it->second;
  bool falls = false;
  for (std::size_t i = 0; i < d.table.size(); ++i) falls = falls || d.table.at(i, "status") == "fell";
  const bool any = d.table.any_number(y);

  Figure f;
  f.rows = lyap ? 2 : 1;
  std::ostringstream s;
  std::string what = "final states over slope";
  if (d.meta.contains("record") && d.meta["record"].is_number_integer())
    what += " (last " + std::to_string(d.meta["record"].get<long>()) + " steps of each walk)";
  if (lyap) s << stacked_panels(r, 2, what, {"final states", "λ = 0"});
  else s << title_line(r, what);
  s << slope_xrange(d.meta);
  s << "\n# final states: the section state after the transient, at every slope\n";
  if (any) {
    s << "stats " << d.var << " using (" << gp_col(y) << ") nooutput\n";
    s << "y_lo = STATS_min; y_hi = STATS_max; y_pad = (y_hi > y_lo ? 0.06 * (y_hi - y_lo) : 0.05)\n";
    s << "set yrange [y_lo - 2 * y_pad : y_hi + y_pad]\n";
  } else {
    s << "y_lo = 0; y_pad = 0.05\nset yrange [-0.2:1]\n";
  }
  s << "set xlabel " << gp_str(lyap ? "" : axis_label("slope", r.model)) << "\n";
  s << "set ylabel " << gp_str(axis_label(y, r.model)) << "\n";
  s << (lyap ? "set key outside right top\n" : "");
  std::vector<std::string> clauses;
  if (any)
    clauses.push_back(d.var + " using (" + gp_col("slope") + "):(" + gp_col(y) + ") with points pt 7 ps 0.35 lc rgb " +
                      gp_str(controller_colour(r.controller.empty() ? "passive" : r.controller)) +
                      " title 'final states'");
  if (falls)
    clauses.push_back(d.var + " using (" + gp_col("slope") +
                      "):(strcol('status') eq 'fell' ? y_lo - y_pad : NaN) with points pt 2 ps 1.2 lw 2 lc rgb " +
                      gp_str(vermillion) + " title 'fell'");
  if (clauses.empty()) clauses.push_back("NaN notitle");
  s << (lyap ? plot_command(clauses) : plot_with_key_below(clauses));
  if (lyap) {
    s << lyapunov_panel(r, *lyap);
    s << "unset multiplot\n";
  }
  f.body = s.str();
  return f;
}

Figure orbit_summary_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  require_column(d, "slope", r.kind);
  require_column(d, "period_estimate", r.kind);
  std::set<long> periods;
  for (std::size_t i = 0; i < d.table.size(); ++i)
    if (auto p = d.table.number(i, "period_estimate"); p && *p >= 1) periods.insert(std::lround(*p));
  long top = 1;
  while (!periods.empty() && top < *periods.rbegin()) top *= 2;
  const long aperiodic = 2 * top;
  bool fell = false, walked_aperiodic = false;
  for (std::size_t i = 0; i < d.table.size(); ++i) {
    fell = fell || d.table.at(i, "status") == "fell";
    walked_aperiodic = walked_aperiodic || (d.table.at(i, "status") == "walked" && d.table.at(i, "period_estimate").empty());
  }
  const bool lyap = d.table.any_number("lyapunov");

  Figure f;
  f.rows = lyap ? 2 : 1;
  std::ostringstream s;
  const std::string what = "regime over slope";
  if (lyap) s << stacked_panels(r, 2, what, {"period " + std::to_string(top), "aperiodic"}, 0.17);
  else s << title_line(r, what);
  s << slope_xrange(d.meta, 0.02);  // the symbols at the ends stay whole
  s << "\n# the period found after the transient; no period up to the record length: aperiodic\n";
  s << period_colour_function(periods);
  s << "set logscale y 2\nset yrange [0.35:" << gp_num(aperiodic * 1.5) << "]\n";
  s << "set ytics ('fell' 0.5";
  for (long p = 1; p <= top; p *= 2) s << ", '" << p << "' " << p;
  s << ", 'aperiodic' " << aperiodic << ")\n";
  s << "set xlabel " << gp_str(lyap ? "" : axis_label("slope", r.model)) << "\n";
  s << "set ylabel " << gp_str(axis_label("period_estimate", r.model)) << "\n";
  s << (lyap ? "set key outside right top\n" : "");
  std::vector<std::string> clauses;
  for (long p : periods)
    clauses.push_back(d.var + " using (" + gp_col("slope") + "):(" + gp_col("period_estimate") + " == " +
                      std::to_string(p) + " ? " + std::to_string(p) + " : NaN) with points pt 7 ps 1.2 lc rgb " +
                      gp_str(period_colour(p)) + " title " + gp_str("period " + std::to_string(p)));
  if (walked_aperiodic)
    clauses.push_back(d.var + " using (" + gp_col("slope") +
                      "):(strcol('status') eq 'walked' && strcol('period_estimate') eq '' ? " +
                      std::to_string(aperiodic) + " : NaN) with points pt 1 ps 1.2 lw 2 lc rgb " + gp_str(black) +
                      " title 'aperiodic'");
  if (fell)
    clauses.push_back(d.var + " using (" + gp_col("slope") +
                      "):(strcol('status') eq 'fell' ? 0.5 : NaN) with points pt 2 ps 1.2 lw 2 lc rgb " +
                      gp_str(vermillion) + " title 'fell'");
  if (clauses.empty()) clauses.push_back("NaN notitle");
  s << (lyap ? plot_command(clauses) : plot_with_key_below(clauses));
  if (lyap) {
    s << lyapunov_panel(r, d);
    s << "unset multiplot\n";
  }
  f.body = s.str();
  return f;
}

Figure branches_figure(const FigureRequest& r) {
  // Either file of a continuation run may be given; the other is drawn when it is beside it.
  const FigureData* br = nullptr;
  const FigureData* sp = nullptr;
  if (r.kind == "branches") {
    br = &r.data;
    if (auto it = r.beside.find("special_points"); it != r.beside.end()) sp = &it->second;
  } else {
    sp = &r.data;
    if (auto it = r.beside.find("branches"); it != r.beside.end()) br = &it->second;
  }
  const FigureData& main = br ? *br : *sp;
  const std::vector<std::string> coords = section_columns(main.table);
  if (coords.empty()) throw std::invalid_argument(main.ref + ": has no section-state columns (theta1, theta, omega, ...)");
  const std::string y = coords[0];
  std::ostringstream s;
  s << title_line(r, "gait branches over slope");
  s << slope_xrange(main.meta);
  s << "set xlabel " << gp_str(axis_label("slope", r.model)) << "\n";
  s << "set ylabel " << gp_str(axis_label(y, r.model)) << "\n";
  s << "";
  std::vector<std::string> clauses;
  if (br) {
    require_column(*br, "branch", "branches");
    require_column(*br, "stable", "branches");
    s << "\n# one colour per period; stable solid, unstable dashed: each run of rows of one branch and one\n";
    s << "# stability is a curve (every ::first::last, rows counted from 0), joined to the next run's first row\n";
    std::set<long> titled;
    const CsvTable& t = br->table;
    for (std::size_t a = 0; a < t.size();) {
      std::size_t e = a;
      while (e + 1 < t.size() && t.at(e + 1, "branch") == t.at(a, "branch") && t.at(e + 1, "stable") == t.at(a, "stable")) ++e;
      const bool joined = e + 1 < t.size() && t.at(e + 1, "branch") == t.at(a, "branch");
      const long period = std::lround(t.number(a, "period").value_or(1));
      const bool stable = t.at(a, "stable") == "true";
      titled.insert(period);
      clauses.push_back(br->var + " every ::" + std::to_string(a) + "::" + std::to_string(joined ? e + 1 : e) + " using (" +
                        gp_col("slope") + "):(" + gp_col(y) + ") with lines lw " + (stable ? "2.5 dt 1" : "2 dt 2") +
                        " lc rgb " + gp_str(period_colour(period)) + " notitle");
      a = e + 1;
    }
    for (long p : titled)
      clauses.push_back("keyentry with lines lw 2.5 lc rgb " + gp_str(period_colour(p)) + " title " +
                        gp_str("period " + std::to_string(p)));
    clauses.push_back("keyentry with lines lw 2.5 dt 1 lc rgb " + gp_str(black) + " title 'stable'");
    clauses.push_back("keyentry with lines lw 2 dt 2 lc rgb " + gp_str(black) + " title 'unstable'");
  }
  if (sp && sp->table.size() > 0 && sp->table.has(y)) {
    s << "\n# special points: period doublings, folds, torus (Neimark-Sacker) points, the end of walking\n";
    struct Mark {
      const char* type;
      const char* style;
      const char* title;
    };
    static const Mark marks[] = {
        {"period_doubling", "pt 7 ps 1.8 lc rgb '#000000'", "period doubling"},
        {"fold", "pt 5 ps 1.6 lc rgb '#000000'", "fold"},
        {"torus", "pt 9 ps 2 lc rgb '#000000'", "torus"},
        {"fall", "pt 2 ps 2 lw 3 lc rgb '#D55E00'", "end of walking (fall)"},
        {"boundary", "pt 6 ps 1.4 lw 1.5 lc rgb '#000000'", "end of range"}};
    const std::vector<std::string> types = sp->table.distinct("type");
    for (const auto& m : marks)
      if (std::find(types.begin(), types.end(), m.type) != types.end())
        clauses.push_back(sp->var + " using (" + gp_col("slope") + "):(strcol('type') eq " + gp_str(m.type) + " ? " +
                          gp_col(y) + " : NaN) with points " + m.style + " title " + gp_str(m.title));
    for (const auto& t : types)
      if (std::none_of(std::begin(marks), std::end(marks), [&](const Mark& m) { return t == m.type; }))
        clauses.push_back(sp->var + " using (" + gp_col("slope") + "):(strcol('type') eq " + gp_str(t) + " ? " +
                          gp_col(y) + " : NaN) with points pt 3 ps 1.6 lc rgb '#000000' title " + gp_str(t));
  }
  if (clauses.empty()) clauses.push_back("NaN notitle");
  s << plot_with_key_below(clauses);
  Figure f;
  f.body = s.str();
  return f;
}

}  // namespace saunter::app::detail
