// Figures of closed loops side by side and of learning: comparison, evaluation, learning curves,
// learning-study curves and summary, and the study's statistics over seeds (aggregates with their
// intervals, performance profiles, the curve's aggregate with its band).
#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>

#include "figures.hpp"
#include "gnuplot_script.hpp"
#include "plot_style.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app::detail {
namespace {

using namespace okabe_ito;

// Controllers of one family share a colour (controller_colour); they differ by dash and symbol.
struct LineStyle {
  std::string colour;
  int dash = 1, point = 7;
};

std::map<std::string, LineStyle> controller_styles(const std::vector<std::string>& names) {
  static const int dashes[] = {1, 2, 4, 5, 3};
  static const int points[] = {7, 5, 9, 11, 13};
  std::map<std::string, std::vector<std::string>> family;
  for (const auto& n : names) family[controller_colour(n)].push_back(n);
  std::map<std::string, LineStyle> out;
  for (auto& [colour, members] : family) {
    std::sort(members.begin(), members.end());
    for (std::size_t i = 0; i < members.size(); ++i) out[members[i]] = {colour, dashes[i % 5], points[i % 5]};
  }
  return out;
}

std::string json_string(const nlohmann::json& j, const std::vector<std::string>& path) {
  const nlohmann::json* p = &j;
  for (const auto& k : path) {
    if (!p->is_object() || !p->contains(k)) return "";
    p = &(*p)[k];
  }
  return p->is_string() ? p->get<std::string>() : "";
}

double json_number(const nlohmann::json& j, const std::vector<std::string>& path, double fallback) {
  const nlohmann::json* p = &j;
  for (const auto& k : path) {
    if (!p->is_object() || !p->contains(k)) return fallback;
    p = &(*p)[k];
  }
  return p->is_number() ? p->get<double>() : fallback;
}

// A success-rate figure's end: the threshold's line, a note when there are no runs, the key below.
Figure success_figure(std::ostringstream& s, std::vector<std::string> clauses, double threshold, bool empty) {
  if (std::isfinite(threshold))
    clauses.push_back(gp_num(threshold) + " with lines dt 2 lw 1.5 lc rgb '#7F7F7F' title " +
                      gp_str("threshold " + format_g(threshold, 3)));
  if (empty) {
    s << "set label 'no runs in this file' at graph 0.5, graph 0.5 center\n";
    clauses = {"NaN notitle"};
  }
  s << plot_with_key_below(clauses);
  Figure f;
  f.body = s.str();
  return f;
}

// gnuplot's position of a preset on a categorical axis: 0, 1, ... in order of appearance.
std::string preset_index_function(const std::vector<std::string>& presets) {
  std::string f = "preset_index(p) = ";
  for (std::size_t i = 0; i < presets.size(); ++i) f += "p eq " + gp_str(presets[i]) + " ? " + std::to_string(i) + " : ";
  return f + "NaN\n";
}

std::string preset_tics(const std::vector<std::string>& presets) {
  std::string t = "set xtics (";
  for (std::size_t i = 0; i < presets.size(); ++i) t += (i ? ", " : "") + gp_str(presets[i]) + " " + std::to_string(i);
  return t + ")\nset xrange [-0.6:" + format_g(static_cast<double>(presets.size()) - 0.4, 6) + "]\n";
}

// The walks from Table 3 states a and b: one row of symbols per state, the controllers side by side
// in each row, the symbol saying how the walk ended.
std::string table3_panel(const FigureData& d, const std::vector<std::string>& names,
                         const std::map<std::string, std::string>& select, const std::map<std::string, LineStyle>& styles) {
  std::ostringstream s;
  s << "unset logscale y\nset yrange [-0.6:1.6]\nset ytics ('b' 0, 'a' 1)\nset ylabel 'Table 3 start'\n";
  s << "set key outside right top\n";
  const double n = static_cast<double>(names.size());
  std::vector<std::string> clauses;
  s << "# the symbol of an outcome: converged (filled), still walking after the steps (open), fell (cross)\n";
  for (std::size_t i = 0; i < names.size(); ++i) {
    const LineStyle& st = styles.at(names[i]);
    const double offset = (static_cast<double>(i) - (n - 1) / 2) * std::min(0.2, 0.8 / std::max(1.0, n));
    for (const auto& [column, row] : {std::pair<std::string, int>{"outcome_a", 1}, {"outcome_b", 0}}) {
      const std::string o = "strcol(" + gp_str(column) + ")";
      const std::pair<std::string, int> outcomes[] = {
          {o + " eq 'converged'", 7}, {o + " eq 'walking'", 6},
          {o + " ne 'converged' && " + o + " ne 'walking' && " + o + " ne ''", 2}};
      for (const auto& [test, point] : outcomes)
        clauses.push_back(d.var + " using (" + gp_col("slope") + "):(" + select.at(names[i]) + " && " + test + " ? " +
                          gp_num(row + offset) + " : NaN) with points pt " + std::to_string(point) +
                          " ps 1.5 lw 2 lc rgb " + gp_str(st.colour) + " notitle");
    }
  }
  clauses.push_back("keyentry with points pt 7 ps 1.5 lc rgb '#000000' title 'converged'");
  clauses.push_back("keyentry with points pt 6 ps 1.5 lw 2 lc rgb '#000000' title 'still walking'");
  clauses.push_back("keyentry with points pt 2 ps 1.5 lw 2 lc rgb '#000000' title 'fell'");
  s << plot_command(clauses);
  s << "set autoscale y\nset ytics autofreq\n";
  return s.str();
}

}  // namespace

Figure comparison_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  require_column(d, "controller", r.kind);
  require_column(d, "slope", r.kind);
  struct Panel {
    const char* column;
    const char* what;
  };
  static const Panel wanted[] = {{"spectral_radius", "spectral radius of the gait"},
                                 {"basin_fraction", "basin fraction of the standard slice"},
                                 {"outcome_a", "how the walks from Table 3 states a and b end"},
                                 {"walk_u_rms", "effort over the walks"}};
  std::vector<Panel> panels;
  for (const auto& p : wanted)
    if (p.column == std::string("outcome_a") ? d.table.has("outcome_a") && d.table.has("outcome_b") && d.table.size() > 0
                                             : d.table.any_number(p.column))
      panels.push_back(p);
  const std::vector<std::string> names = d.table.distinct("controller");
  const auto select = gp_row_selectors(d.table, "controller");
  const auto styles = controller_styles(names);

  Figure f;
  f.rows = std::max<int>(1, static_cast<int>(panels.size()));
  // Wider than a curve's canvas: the controllers' names sit in a key beside the panels.
  f.scale = 1.2;
  f.aspect = (250.0 + 330.0 * f.rows) / 984.0;
  std::ostringstream s;
  std::vector<std::string> keys;
  for (const auto& n : names) keys.push_back(controller_label(n));
  keys.emplace_back("ρ = 1 (stability limit)");
  keys.emplace_back("still walking");
  s << stacked_panels(r, f.rows, "closed loops over slope", keys, 0.13, 984);
  s << "# one curve per controller; rows of controllers are interleaved, so 'smooth unique' joins each one's points\n";
  s << slope_xrange(d.meta, 0.03);
  s << "set offsets graph 0.02, graph 0.02, graph 0.05, graph 0.05\n";
  if (panels.empty()) s << "set label 'no spectral radius, basin fraction or effort in this file' at graph 0.5, graph 0.5 center\nplot NaN notitle\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const std::string col = panels[p].column;
    s << "\n# " << panels[p].what << "\n";
    s << "set xlabel " << gp_str(p + 1 == panels.size() ? axis_label("slope", r.model) : "") << "\n";
    s << "set ylabel " << gp_str(axis_label(col, r.model)) << "\n";
    if (p == 0) s << "set key outside right top\n";
    else s << "unset key\n";
    if (col == "outcome_a") {
      s << table3_panel(d, names, select, styles);
      continue;
    }
    std::vector<std::string> clauses;
    if (col == "spectral_radius") s << "set logscale y\n";
    else s << "unset logscale y\n";
    if (col == "basin_fraction") s << "set yrange [0:*]\n";
    else s << "set autoscale y\n";
    for (const auto& n : names) {
      bool has = false;
      for (std::size_t i = 0; i < d.table.size() && !has; ++i) has = d.table.at(i, "controller") == n && d.table.number(i, col);
      if (!has) continue;
      const LineStyle& st = styles.at(n);
      clauses.push_back(d.var + " using (" + gp_col("slope") + "):(" + select.at(n) + " ? " + gp_col(col) +
                        " : NaN) smooth unique with linespoints lw 2.5 dt " + std::to_string(st.dash) + " pt " +
                        std::to_string(st.point) + " ps 1.2 lc rgb " + gp_str(st.colour) + " title " + gp_str(controller_label(n)));
    }
    if (col == "spectral_radius")
      clauses.push_back("1 with lines dt 3 lw 1.5 lc rgb '#7F7F7F' title 'ρ = 1 (stability limit)'");
    s << plot_command(clauses);
  }
  s << "unset multiplot\n";
  f.body = s.str();
  return f;
}

Figure evaluation_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"slope", "success"}) require_column(d, c, r.kind);
  const bool table3_col = d.table.has("table3");
  bool grid = false, table3 = false;
  for (std::size_t i = 0; i < d.table.size(); ++i) (table3_col && d.table.at(i, "table3") == "true" ? table3 : grid) = true;
  const std::string colour = controller_colour(r.controller.empty() ? "policy" : r.controller);
  std::ostringstream s;
  s << title_line(r, "success on the evaluation set by slope");
  s << "set xlabel " << gp_str(axis_label("slope", r.model)) << "\n";
  s << "set ylabel 'success rate'\nset yrange [-0.05:1.12]\nset ytics 0, 0.2, 1\n";
  s << "set offsets graph 0.04, graph 0.04, 0, 0\n";
  s << "success01 = \"(strcol('success') eq 'true' ? 1 : 0)\"\n";
  std::vector<std::string> clauses;
  const std::string on_grid = table3_col ? "strcol('table3') eq 'false'" : "1";
  if (grid) {
    s << "# the share of successful starts at each slope of the set: 'smooth unique' averages the 0/1 of its rows\n";
    clauses.push_back(d.var + " using (" + gp_col("slope") + "):(" + on_grid +
                      " ? @success01 : NaN) smooth unique with linespoints pt 7 ps 1.3 lw 2.5 lc rgb " + gp_str(colour) +
                      " title 'perturbed starts (share per slope)'");
  }
  if (table3) {
    clauses.push_back(d.var + " using (" + gp_col("slope") +
                      "):(strcol('table3') eq 'true' ? @success01 : NaN) with points pt 5 ps 1.8 lc rgb " + gp_str(black) +
                      " title 'Table 3 states (1: success)'");
    if (d.table.has("label"))
      clauses.push_back(d.var + " using (" + gp_col("slope") +
                        "):(strcol('table3') eq 'true' ? @success01 : NaN):(strcol('label')) with labels offset 0,1.2 notitle");
  }
  if (clauses.empty()) clauses.push_back("NaN notitle");
  s << plot_with_key_below(clauses);
  Figure f;
  f.body = s.str();
  return f;
}

Figure learning_curve_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"updates", "success_rate"}) require_column(d, c, r.kind);
  const std::string actors = json_string(d.meta, {"parameters", "actors"});
  const std::string colour = actors.empty() ? controller_colour("policy") : preset_colour(actors);
  const bool wall = d.table.any_number("wall_time");
  Figure f;
  f.rows = wall ? 2 : 1;
  std::ostringstream s;
  std::string what = "learning curve";
  if (!actors.empty()) what += " (" + actors + ")";
  if (wall) s << stacked_panels(r, 2, what, {});
  else s << title_line(r, what);
  s << "set yrange [-0.03:1.03]\nset ylabel 'success rate'\nunset key\n";
  const std::string line = ") with linespoints pt 7 ps 0.8 lw 2.5 lc rgb " + gp_str(colour);
  s << "\n# success rate of the greedy policy at each evaluation, over learner updates\n";
  s << "set xlabel " << gp_str(axis_label("updates", r.model)) << "\n";
  s << "plot " << d.var << " using (" << gp_col("updates") << "):(" << gp_col("success_rate") << line << " notitle\n";
  if (wall) {
    s << "\n# the same over wall-clock time\n";
    s << "set xlabel " << gp_str(axis_label("wall_time", r.model)) << "\n";
    s << "plot " << d.var << " using (" << gp_col("wall_time") << "):(" << gp_col("success_rate") << line << " notitle\n";
    s << "unset multiplot\n";
  }
  f.body = s.str();
  return f;
}

Figure study_curves_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"preset", "seed", "updates", "success_rate"}) require_column(d, c, r.kind);
  const std::vector<std::string> presets = d.table.distinct("preset");
  const double threshold = json_number(d.meta, {"parameters", "threshold"}, NAN);
  std::ostringstream s;
  long seeds = static_cast<long>(d.table.distinct("seed").size());
  s << title_line(r, "learning study: success rate over updates (median and range of " + std::to_string(seeds) +
                         (seeds == 1 ? " seed)" : " seeds)"));
  s << "presets = " << gp_str([&] {
    std::string p;
    for (const auto& x : presets) p += (p.empty() ? "" : " ") + x;
    return p;
  }()) << "\n";
  s << R"(
# Median, min and max over seeds at each evaluation, per preset, into $STUDY (one block per preset,
# columns updates, median, min, max): the evaluation points of a preset, then the statistics of its
# rows at each.
set format x '%.17g'
set print $STUDY
do for [k = 1:words(presets)] {
  p = word(presets, k)
  set table $POINTS
  plot )"
    << d.var << " using (" << gp_col("updates") << R"():(strcol('preset') eq p ? 1 : NaN) smooth frequency
  unset table
  do for [i = 1:|$POINTS|] {
    line = $POINTS[i]
    if (strlen(line) > 0 && line[1:1] ne '#') {
      u = real(word(line, 1))
      stats )"
    << d.var << " using (strcol('preset') eq p && " << gp_col("updates") << " == u ? " << gp_col("success_rate")
    << R"( : NaN) nooutput
      print sprintf('%.17g,%.17g,%.17g,%.17g', u, STATS_median, STATS_min, STATS_max)
    }
  }
  print ''
  print ''
}
unset print
set format x '% h'
)";
  s << "set xlabel " << gp_str(axis_label("updates", r.model)) << "\n";
  s << "set ylabel 'success rate'\nset yrange [-0.03:1.03]\n";
  s << "set style fill transparent solid 0.2 noborder\n";
  s << "set datafile nocolumnheaders   # $STUDY has none\n";
  std::vector<std::string> clauses;
  for (std::size_t k = 0; k < presets.size(); ++k) {
    const std::string c = gp_str(preset_colour(presets[k]));
    clauses.push_back("$STUDY index " + std::to_string(k) + " using 1:3:4 with filledcurves lc rgb " + c + " notitle");
    // Points too: a preset whose runs all stop at their first evaluation (the threshold met) has one.
    clauses.push_back("$STUDY index " + std::to_string(k) + " using 1:2 with linespoints pt 7 ps 0.9 lw 2.5 lc rgb " + c +
                      " title " + gp_str(presets[k] + " (median, range)"));
  }
  return success_figure(s, clauses, threshold, presets.empty());
}

Figure study_summary_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"preset", "seed", "reached", "time_to_threshold", "wall_time"}) require_column(d, c, r.kind);
  const std::vector<std::string> presets = d.table.distinct("preset");
  // Seeds spread around their preset's position so that equal times stay visible.
  double smin = INFINITY, smax = -INFINITY;
  for (std::size_t i = 0; i < d.table.size(); ++i)
    if (auto sd = d.table.number(i, "seed")) smin = std::min(smin, *sd), smax = std::max(smax, *sd);
  const double span = smax > smin ? smax - smin : 1.0;
  const std::string jitter = "(preset_index(strcol('preset')) - 0.18 + 0.16 * (" + gp_col("seed") + " - (" +
                             gp_num(std::isfinite(smin) ? smin : 0.0) + ")) / " + gp_num(span) + ")";
  std::ostringstream s;
  s << title_line(r, "learning study: time to reach the success threshold");
  s << preset_index_function(presets) << preset_tics(presets);
  s << "set xlabel 'preset'\nset ylabel 'time to threshold [h]'\nset logscale y\nset format y '%g'\n";
  s << "set offsets 0, 0, graph 0.1, graph 0.1\n";
  std::vector<std::string> clauses;
  bool reached_any = false, unreached_any = false;
  std::vector<bool> reached(presets.size(), false);
  for (std::size_t i = 0; i < d.table.size(); ++i) {
    const bool ok = d.table.number(i, "reached").value_or(0) == 1 && d.table.number(i, "time_to_threshold");
    (ok ? reached_any : unreached_any) = true;
    if (ok)
      for (std::size_t k = 0; k < presets.size(); ++k)
        if (presets[k] == d.table.at(i, "preset")) reached[k] = true;
  }
  // The median over the seeds that reached the threshold, marked by a bar.
  for (std::size_t k = 0; k < presets.size(); ++k) {
    if (!reached[k]) continue;
    s << "stats " << d.var << " using (strcol('preset') eq " << gp_str(presets[k]) << " && " << gp_col("reached")
      << " == 1 ? " << gp_col("time_to_threshold") << " / 3600 : NaN) nooutput\n";
    s << "set arrow from " << k << " - 0.25, first STATS_median to " << k
      << " + 0.05, first STATS_median nohead lw 3 lc rgb '#000000' front\n";
  }
  if (reached_any) {
    for (std::size_t k = 0; k < presets.size(); ++k)
      clauses.push_back(d.var + " using " + jitter + ":(strcol('preset') eq " + gp_str(presets[k]) + " && " +
                        gp_col("reached") + " == 1 ? " + gp_col("time_to_threshold") +
                        " / 3600 : NaN) with points pt 7 ps 1.6 lc rgb " + gp_str(preset_colour(presets[k])) + " notitle");
    clauses.push_back("keyentry with points pt 7 ps 1.6 lc rgb '#7F7F7F' title 'a seed (reached)'");
    clauses.push_back("keyentry with lines lw 3 lc rgb '#000000' title 'median of the seeds'");
  }
  if (unreached_any) {
    clauses.push_back(d.var + " using " + jitter + ":(" + gp_col("reached") + " == 0 ? " + gp_col("wall_time") +
                      " / 3600 : NaN) with points pt 8 ps 1.6 lw 2 lc rgb '#7F7F7F' title 'not reached (run length)'");
  }
  if (d.table.any_number("paper_hours"))
    clauses.push_back(d.var + " using (preset_index(strcol('preset')) + 0.25):(" + gp_col("paper_hours") +
                      ") with points pt 5 ps 1.8 lc rgb '#000000' title 'the paper (Table 2)'");
  if (clauses.empty()) clauses.push_back("NaN notitle");
  s << plot_with_key_below(clauses);
  Figure f;
  f.body = s.str();
  return f;
}

namespace {

// How the statistics' files name a measure, on an axis.
std::string measure_axis(const std::string& m) {
  if (m == "updates_to_threshold") return "updates to threshold";
  if (m == "steps_to_threshold") return "env. steps to threshold";
  if (m == "time_to_threshold") return "wall time to threshold [s]";
  if (m == "best_evaluation_success") return "best policy's success";
  if (m == "final_mfpt") return "final policy's MFPT [steps]";
  return m;
}

// The statistic as a reader knows it.
std::string statistic_name(const CsvTable& t) {
  const std::string s = t.size() && t.has("statistic") ? t.at(0, "statistic") : "";
  return s == "iqm" ? "IQM" : s.empty() ? "aggregate" : s;
}

// gnuplot: x when it is a finite number, else y (the files write a censored value as inf).
const char* kFiniteOr = "finite_or(x, y) = (x == x && abs(x) < 1e300) ? x : y\n";

}  // namespace

Figure study_statistics_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"preset", "measure", "estimate", "lo", "hi"}) require_column(d, c, r.kind);
  const std::vector<std::string> presets = d.table.distinct("preset"), measures = d.table.distinct("measure");
  const auto by_preset = gp_row_selectors(d.table, "preset");
  Figure f;
  f.rows = std::max<int>(1, static_cast<int>(measures.size()));
  f.aspect = (200.0 + 260.0 * f.rows) / 820.0;
  std::ostringstream s;
  s << stacked_panels(r, f.rows, "learning study: " + statistic_name(d.table) + " over seeds with its 95% interval", {},
                      0.16);
  s << kFiniteOr << preset_index_function(presets) << preset_tics(presets) << "unset key\n";
  s << "# a censored aggregate (runs that never reached the threshold, policies that never fell) is\n"
       "# written 'censored'; an interval that reaches censored runs is an arrow to the top of its panel\n";
  if (measures.empty()) s << "set label 'no statistics in this file' at graph 0.5, graph 0.5 center\nplot NaN notitle\n";
  for (std::size_t m = 0; m < measures.size(); ++m) {
    const std::string& name = measures[m];
    s << "\n# " << measure_axis(name) << "\n";
    s << "unset label\nunset arrow\n";
    s << "set xlabel " << gp_str(m + 1 == measures.size() ? "preset" : "") << "\n";
    s << "set ylabel " << gp_str(measure_axis(name)) << "\n";
    s << (name == "final_mfpt" ? "set logscale y\n" : "unset logscale y\n");
    s << "set offsets 0, 0, graph 0.12, graph 0.12\n";
    bool points = false;               // a finite estimate to plot
    double from_min = INFINITY, from_max = -INFINITY;  // where the arrows start
    for (std::size_t i = 0; i < d.table.size(); ++i) {
      if (d.table.at(i, "measure") != name) continue;
      const auto k = std::find(presets.begin(), presets.end(), d.table.at(i, "preset")) - presets.begin();
      const auto est = d.table.number(i, "estimate"), lo = d.table.number(i, "lo");
      const bool est_censored = d.table.at(i, "estimate") == "inf", hi_censored = d.table.at(i, "hi") == "inf";
      const std::string colour = gp_str(preset_colour(presets[k]));
      // The arrow starts at the estimate, or at a censored estimate's finite lower bound.
      const std::optional<double> from = est_censored ? lo : est;
      if (est_censored)
        s << "set label 'censored' at " << k << ", graph 0.3 center textcolor rgb " << colour << "\n";
      if (from && hi_censored) {
        from_min = std::min(from_min, *from), from_max = std::max(from_max, *from);
        s << "set arrow from " << k << ", first " << gp_num(*from) << " to " << k << ", graph 0.98 lw 2 lc rgb "
          << colour << "\n";
      }
      points = points || (est && !est_censored);
    }
    // Nothing to plot but labels and arrows: a range that holds the arrows' starts (or [0, 1]).
    if (points) s << "set autoscale y\n";
    else if (std::isfinite(from_min)) s << "set yrange [" << gp_num(from_min / 2) << ":" << gp_num(from_max * 2) << "]\n";
    else s << "set yrange [0:1]\n";
    std::vector<std::string> clauses;
    for (const auto& p : presets) {
      const std::string sel = "(" + by_preset.at(p) + " && strcol('measure') eq " + gp_str(name) + ")";
      clauses.push_back(d.var + " using (preset_index(strcol('preset'))):(" + sel + " ? finite_or(" + gp_col("estimate") +
                        ", NaN) : NaN):(finite_or(" + gp_col("lo") + ", " + gp_col("estimate") + ")):(finite_or(" +
                        gp_col("hi") + ", " + gp_col("estimate") + ")) with yerrorbars pt 7 ps 1.6 lw 2.5 lc rgb " +
                        gp_str(preset_colour(p)) + " notitle");
    }
    if (!points) clauses = {"NaN notitle"};
    s << plot_command(clauses);
  }
  s << "unset multiplot\n";
  f.body = s.str();
  return f;
}

Figure study_profiles_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"preset", "measure", "threshold", "fraction", "lo", "hi"}) require_column(d, c, r.kind);
  const std::vector<std::string> presets = d.table.distinct("preset"), measures = d.table.distinct("measure");
  const auto by_preset = gp_row_selectors(d.table, "preset");
  const bool bands = d.table.any_number("lo");
  Figure f;
  f.rows = std::max<int>(1, static_cast<int>(measures.size()));
  f.aspect = (200.0 + 300.0 * f.rows) / 820.0;
  std::vector<std::string> keys;
  for (const auto& p : presets) keys.push_back(p);
  std::ostringstream s;
  s << stacked_panels(r, f.rows, std::string("performance profiles") + (bands ? " (95% bootstrap bands)" : ""), keys);
  s << "set ylabel 'fraction of runs above'\nset yrange [-0.02:1.02]\nset key outside right top\n";
  s << "set style fill transparent solid 0.2 noborder\n";
  if (measures.empty()) s << "set label 'no profiles in this file' at graph 0.5, graph 0.5 center\nplot NaN notitle\n";
  for (const auto& name : measures) {
    s << "\n# " << measure_axis(name) << "\n";
    s << "set xlabel " << gp_str(measure_axis(name)) << "\n";
    s << (name == "final_mfpt" ? "set logscale x\n" : "unset logscale x\n");
    std::vector<std::string> clauses;
    for (const auto& p : presets) {
      const std::string sel = "(" + by_preset.at(p) + " && strcol('measure') eq " + gp_str(name) + ")";
      const std::string c = gp_str(preset_colour(p));
      if (bands)
        clauses.push_back(d.var + " using (" + sel + " ? " + gp_col("threshold") + " : NaN):(" + gp_col("lo") + "):(" +
                          gp_col("hi") + ") with filledcurves lc rgb " + c + " notitle");
      clauses.push_back(d.var + " using (" + sel + " ? " + gp_col("threshold") + " : NaN):(" + gp_col("fraction") +
                        ") with steps lw 2.5 lc rgb " + c + " title " + gp_str(p));
    }
    if (clauses.empty()) clauses.push_back("NaN notitle");
    s << plot_command(clauses);
  }
  s << "unset multiplot\n";
  f.body = s.str();
  return f;
}

Figure study_curve_statistics_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"preset", "updates", "estimate", "lo", "hi"}) require_column(d, c, r.kind);
  const std::vector<std::string> presets = d.table.distinct("preset");
  const auto by_preset = gp_row_selectors(d.table, "preset");
  const bool bands = d.table.any_number("lo");
  const double threshold = json_number(d.meta, {"parameters", "threshold"}, NAN);
  const double seeds = json_number(d.meta, {"parameters", "seeds"}, NAN);
  std::ostringstream s;
  std::string what = "learning study: " + statistic_name(d.table) + " of the validation success";
  if (std::isfinite(seeds)) what += " over " + format_g(seeds, 6) + " seeds";
  if (bands) what += " with its 95% interval";
  s << title_line(r, what);
  s << "set xlabel " << gp_str(axis_label("updates", r.model)) << "\n";
  s << "set ylabel 'success rate'\nset yrange [-0.03:1.03]\n";
  s << "set style fill transparent solid 0.2 noborder\n";
  s << "# a run stopped at the threshold counts with its last success rate at later evaluations\n";
  std::vector<std::string> clauses;
  for (const auto& p : presets) {
    const std::string c = gp_str(preset_colour(p));
    if (bands)
      clauses.push_back(d.var + " using (" + by_preset.at(p) + " ? " + gp_col("updates") + " : NaN):(" + gp_col("lo") +
                        "):(" + gp_col("hi") + ") with filledcurves lc rgb " + c + " notitle");
    clauses.push_back(d.var + " using (" + by_preset.at(p) + " ? " + gp_col("updates") + " : NaN):(" + gp_col("estimate") +
                      ") with linespoints pt 7 ps 0.9 lw 2.5 lc rgb " + c + " title " + gp_str(p));
  }
  return success_figure(s, clauses, threshold, presets.empty());
}

}  // namespace saunter::app::detail
