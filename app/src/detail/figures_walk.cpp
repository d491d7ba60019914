// Figures of walks and gaits at one slope: steps, trajectory, fixed points.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "figures.hpp"
#include "gnuplot_script.hpp"
#include "plot_style.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app::detail {
namespace {

using namespace okabe_ito;

// Colours of the coordinates of one panel, in order.
const char* series_colour(std::size_t i) {
  static const char* c[] = {blue, vermillion, bluish_green, reddish_purple, orange, sky_blue};
  return c[i % 6];
}

bool is_rate(const std::string& c) { return c.rfind("dtheta", 0) == 0 || c == "omega" || c == "dphi"; }

std::string slope_note(const nlohmann::json& meta) {
  if (meta.contains("slope") && meta["slope"].is_number()) return ", slope " + format_g(meta["slope"].get<double>(), 6) + " rad";
  return "";
}

// "fell: hip_too_low" (the reasons of the fall rows of a steps CSV).
std::string fall_title(const FigureData& d) {
  std::vector<std::string> reasons;
  for (std::size_t i = 0; i < d.table.size(); ++i)
    if (d.table.at(i, "status") == "fell" && !d.table.at(i, "fall_reason").empty()) {
      const std::string& why = d.table.at(i, "fall_reason");
      if (std::find(reasons.begin(), reasons.end(), why) == reasons.end()) reasons.push_back(why);
    }
  std::string title = "fell";
  for (std::size_t i = 0; i < reasons.size(); ++i) title += (i ? ", " : ": ") + reasons[i];
  return title;
}

// The fall rows of a steps CSV, marked on one panel.
std::string fall_clause(const FigureData& d, const std::string& column, bool titled) {
  const std::string title = fall_title(d);
  return ", \\\n     " + d.var + " using (" + gp_col("step") + "):(strcol('status') eq 'fell' ? " + gp_col(column) +
         " : NaN) with points pt 2 ps 2.5 lw 3 lc rgb " + gp_str(vermillion) + " " +
         (titled ? "title " + gp_str(title) : std::string("notitle"));
}

}  // namespace

Figure steps_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  require_column(d, "step", r.kind);
  const std::vector<std::string> coords = section_columns(d.table);
  if (coords.empty()) throw std::invalid_argument(d.ref + ": has no section-state columns (theta1, theta, omega, ...)");
  std::vector<std::string> angles, rates;
  for (const auto& c : coords) (is_rate(c) ? rates : angles).push_back(c);
  bool falls = false;
  for (std::size_t i = 0; i < d.table.size(); ++i) falls = falls || d.table.at(i, "status") == "fell";

  Figure f;
  std::ostringstream s;
  std::vector<std::vector<std::string>> panels;
  if (!angles.empty()) panels.push_back(angles);
  if (!rates.empty()) panels.push_back(rates);
  f.rows = static_cast<int>(panels.size());
  const std::string what = "section state per step" + slope_note(d.meta);
  if (f.rows > 1) s << stacked_panels(r, f.rows, what, {falls ? fall_title(d) : std::string("θ₁")});
  else s << title_line(r, what);
  s << "set key outside right top\n";
  // Whole steps on the axis, spaced 1-2-5 with at most ten intervals.
  double last = 1;
  for (std::size_t i = 0; i < d.table.size(); ++i) last = std::max(last, d.table.number(i, "step").value_or(0));
  long tic = 1;
  for (long decade = 1; last / static_cast<double>(tic) > 10; decade *= 10)
    for (long k : {1L, 2L, 5L})
      if (last / static_cast<double>(tic = k * decade) <= 10) break;
  s << "set xtics " << tic << "\nset mxtics\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const auto& cols = panels[p];
    s << "\n# " << (is_rate(cols[0]) ? "rates" : "angles") << "\n";
    s << "set xlabel " << gp_str(p + 1 == panels.size() ? axis_label("step", r.model) : "") << "\n";
    const std::string first = axis_label(cols[0], r.model);
    s << "set ylabel "
      << gp_str(cols.size() == 1 ? first : (is_rate(cols[0]) ? "rates " : "angles ") + first.substr(first.find('[')))
      << "\n";
    s << "plot ";
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const std::string label = axis_label(cols[i], r.model);
      const auto at = std::find(coords.begin(), coords.end(), cols[i]) - coords.begin();
      s << (i ? ", \\\n     " : "") << d.var << " using (" << gp_col("step") << "):(" << gp_col(cols[i])
        << ") with linespoints pt 7 ps 0.7 lw 2 lc rgb " << gp_str(series_colour(static_cast<std::size_t>(at)))
        << " title " << gp_str(label.substr(0, label.find(' ')));
    }
    if (falls)
      for (std::size_t i = 0; i < cols.size(); ++i) s << fall_clause(d, cols[i], i == 0);
    s << "\n";
  }
  if (f.rows > 1) s << "unset multiplot\n";
  f.body = s.str();
  return f;
}

Figure trajectory_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  require_column(d, "t", r.kind);
  std::vector<std::string> angles, rates;
  for (const auto& h : d.table.header()) {
    if (h.rfind("theta", 0) == 0 || h == "phi") angles.push_back(h);
    if (h.rfind("dtheta", 0) == 0 || h == "dphi") rates.push_back(h);
  }
  if (angles.empty()) throw std::invalid_argument(d.ref + ": has no angle columns (theta1, theta2, theta)");
  const std::string a = angles[0];
  const std::string da = rates.empty() ? std::string() : "d" + a;
  const bool phase = !da.empty() && d.table.has(da);

  Figure f;
  f.cols = phase ? 2 : 1;
  std::ostringstream s;
  const std::string what = "trajectory" + slope_note(d.meta);
  if (phase) {
    s << "set multiplot layout 1,2 title " << gp_str(figure_title(r, what)) << "\n";
  } else {
    s << title_line(r, what);
  }
  s << "\n# angles over time (the jumps are the heel strikes, where the legs swap)\n";
  s << "set key top right\nset offsets 0, 0, graph 0.18, 0   # a band above the curves for the key\n";
  s << "set xlabel " << gp_str(axis_label("t", r.model)) << "\n";
  s << "set ylabel " << gp_str("angles [rad]") << "\n";
  s << "plot ";
  for (std::size_t i = 0; i < angles.size(); ++i) {
    const std::string label = axis_label(angles[i], r.model);
    s << (i ? ", \\\n     " : "") << d.var << " using (" << gp_col("t") << "):(" << gp_col(angles[i]) << ") with lines lw 2 lc rgb "
      << gp_str(series_colour(i)) << " title " << gp_str(label.substr(0, label.find(' ')));
  }
  s << "\n";
  if (phase) {
    // Each leg's angle against its rate, in the colours of the left panel; the legs swap at heel
    // strike, so a period-1 gait is one closed curve per leg joined by the impact jumps.
    s << "\n# phase portraits: each angle against its rate\n";
    s << "set key top right\n";
    s << "set xlabel " << gp_str("angle [rad]") << "\n";
    const std::string rate_label = axis_label(da, r.model);  // "θ̇₁ [rad/s]": the unit of every rate
    s << "set ylabel " << gp_str("angular rate " + rate_label.substr(rate_label.find('['))) << "\n";
    s << "plot ";
    std::size_t drawn = 0;
    for (std::size_t i = 0; i < angles.size(); ++i) {
      const std::string rate = "d" + angles[i];
      if (!d.table.has(rate)) continue;
      const std::string label = axis_label(angles[i], r.model), rlabel = axis_label(rate, r.model);
      s << (drawn++ ? ", \\\n     " : "") << d.var << " using (" << gp_col(angles[i]) << "):(" << gp_col(rate)
        << ") with lines lw 2 lc rgb " << gp_str(series_colour(i)) << " title "
        << gp_str(rlabel.substr(0, rlabel.find(' ')) + " over " + label.substr(0, label.find(' ')));
    }
    s << "\n";
    s << "unset multiplot\n";
  }
  f.body = s.str();
  return f;
}

Figure fixed_points_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  const std::vector<std::string> coords = section_columns(d.table);
  if (coords.empty()) throw std::invalid_argument(d.ref + ": has no section-state columns (theta1, theta, omega, ...)");
  const std::string x = coords.size() > 1 ? coords[0] : "slope";
  const std::string y = coords.size() > 1 ? coords[1] : coords[0];
  require_column(d, x, r.kind);
  std::ostringstream s;
  s << title_line(r, "gaits (fixed points of the step map)" + slope_note(d.meta));
  s << "set xlabel " << gp_str(axis_label(x, r.model)) << "\n";
  s << "set ylabel " << gp_str(axis_label(y, r.model)) << "\n";
  s << "set offsets graph 0.1, graph 0.1, graph 0.1, graph 0.1\n";
  const std::vector<std::string> stab = d.table.distinct("stable");
  const std::string xy = std::string("(").append(gp_col(x)) + "):(";
  std::vector<std::string> clauses;
  if (std::find(stab.begin(), stab.end(), "true") != stab.end())
    clauses.push_back(d.var + " using " + xy + "strcol('stable') eq 'true' ? " + gp_col(y) +
                      " : NaN) with points pt 7 ps 2 lc rgb " + gp_str(blue) + " title 'stable'");
  if (std::find(stab.begin(), stab.end(), "false") != stab.end())
    clauses.push_back(d.var + " using " + xy + "strcol('stable') eq 'false' ? " + gp_col(y) +
                      " : NaN) with points pt 6 ps 2 lw 2 lc rgb " + gp_str(vermillion) + " title 'unstable'");
  if (d.table.has("id") && d.table.has("period"))
    clauses.push_back(d.var + " using " + xy + gp_col(y) + "):(sprintf('%d (period %d)', " + gp_col("id") + ", " +
                      gp_col("period") + ")) with labels offset 0,1.5 notitle");
  if (d.table.size() == 0) {
    s << "set label 'no gait in this file' at graph 0.5, graph 0.5 center\n";
    s << "unset key\nplot [0:1] [0:1] NaN notitle\n";
  } else {
    s << plot_with_key_below(clauses);
  }
  Figure f;
  f.body = s.str();
  return f;
}

}  // namespace saunter::app::detail
