// Figures of metastability on rough terrain: the MFPT over roughness (one line per controller and
// method, with interval bars) and the quasi-stationary distribution over a section slice.
#include <sstream>

#include "figures.hpp"
#include "gnuplot_script.hpp"
#include "plot_style.hpp"

namespace saunter::app::detail {

Figure mfpt_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"controller", "roughness", "method", "mfpt", "mfpt_lo", "mfpt_hi"}) require_column(d, c, r.kind);
  const std::vector<std::string> names = d.table.distinct("controller");
  const auto by_controller = gp_row_selectors(d.table, "controller");
  const auto by_method = gp_row_selectors(d.table, "method");
  Figure f;
  std::ostringstream s;
  s << title_line(r, "mean first-passage time over roughness");
  s << "set xlabel " << gp_str("roughness: sd of a step's slope [rad]") << "\n";
  s << "set ylabel " << gp_str("mean first-passage time [steps]") << "\n";
  s << "set logscale y\nset key top right opaque box\nset xtics format '%g'\n";
  s << "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n";
  s << "# solid lines: Monte Carlo (bars: 95% interval); dashed: Markov chain (bars: its band over the mesh)\n";
  std::vector<std::string> clauses;
  for (const auto& n : names)
    for (const auto& [method, dash] : {std::pair<std::string, int>{"monte-carlo", 1}, {"chain", 2}}) {
      if (!by_method.count(method)) continue;
      const std::string sel = "(" + by_controller.at(n) + " && " + by_method.at(method) + ")";
      const std::string colour = gp_str(controller_colour(n));
      const std::string label = controller_label(n) + (method == "chain" ? " (chain)" : " (Monte Carlo)");
      clauses.push_back(d.var + " using (" + gp_col("roughness") + "):(" + sel + " ? " + gp_col("mfpt") + " : NaN):(" +
                        gp_col("mfpt_lo") + "):(" + gp_col("mfpt_hi") + ") with yerrorlines lw 2 dt " +
                        std::to_string(dash) + " pt " + (method == "chain" ? "6" : "7") + " lc rgb " + colour +
                        " title " + gp_str(label));
    }
  s << plot_command(clauses);
  f.body = s.str();
  return f;
}

Figure qsd_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"controller", "roughness", "qsd"}) require_column(d, c, r.kind);
  const std::vector<std::string> coords = section_columns(d.table);
  if (coords.empty()) throw std::invalid_argument(d.ref + ": has no section coordinates, which a " + r.kind + " figure needs");
  Figure f;
  std::ostringstream s;
  // The first chain of the file (its first controller at its first roughness): one distribution.
  const std::string ctl = d.table.size() ? d.table.at(0, "controller") : "";
  const std::string rough = d.table.size() ? d.table.at(0, "roughness") : "";
  const auto by_controller = gp_row_selectors(d.table, "controller");
  const std::string sel = d.table.size() ? "(" + by_controller.at(ctl) + " && strcol('roughness') eq " + gp_str(rough) + ")" : "0";
  f.note = "the chain of " + controller_label(ctl) + " at roughness " + rough +
           (coords.size() > 2 ? "; cells of every " + coords[2] + " drawn over the first two coordinates" : "");
  s << title_line(r, "quasi-stationary distribution, " + controller_label(ctl) + ", sd " + rough);
  s << "set xlabel " << gp_str(axis_label(coords[0], r.model)) << "\n";
  if (coords.size() > 1) s << "set ylabel " << gp_str(axis_label(coords[1], r.model)) << "\n";
  else s << "set ylabel " << gp_str("quasi-stationary probability") << "\n";
  s << "set cblabel " << gp_str("log10 quasi-stationary probability") << "\nset palette defined (0 '#440154', 1 '#31688E', 2 '#35B779', 3 '#FDE725')\nunset key\n";
  if (coords.size() > 1)
    s << "plot " << d.var << " using (" << gp_col(coords[0]) << "):(" << sel << " ? " << gp_col(coords[1])
      << " : NaN):(log10(" << gp_col("qsd") << ")) with points pt 5 ps 0.5 lc palette\n";
  else
    s << "set logscale y\nplot " << d.var << " using (" << gp_col(coords[0]) << "):(" << sel << " ? " << gp_col("qsd")
      << " : NaN) with impulses lw 3 lc rgb '#0072B2'\n";
  f.body = s.str();
  return f;
}

}  // namespace saunter::app::detail
