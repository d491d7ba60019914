// Figures of basins of attraction: the map (cells coloured by outcome), the attractors, the basin
// size over slope.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/Dense>

#include "figures.hpp"
#include "gnuplot_script.hpp"
#include "plot_style.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app::detail {
namespace {

using namespace okabe_ito;

struct Axis {
  std::string name;
  double lo = 0, hi = 1;
  long cells = 1;
  std::vector<double> direction;  // direction mode
  double width() const { return (hi - lo) / static_cast<double>(cells); }
  double centre(long i) const { return lo + (static_cast<double>(i) + 0.5) * width(); }
};

std::vector<Axis> grid_axes(const FigureData& d) {
  const nlohmann::json& g = d.meta.contains("grid") ? d.meta["grid"] : nlohmann::json();
  if (!g.is_object() || !g.contains("axes") || !g["axes"].is_array() || g["axes"].empty() || g["axes"].size() > 3)
    throw std::invalid_argument(d.ref + ": its meta.json has no \"grid\" with 1-3 axes (name, lo, hi, cells)");
  std::vector<Axis> axes;
  for (const auto& a : g["axes"]) {
    Axis x;
    try {
      x.name = a.at("name").get<std::string>();
      x.lo = a.at("lo").get<double>();
      x.hi = a.at("hi").get<double>();
      x.cells = a.at("cells").get<long>();
      if (a.contains("direction")) x.direction = a["direction"].get<std::vector<double>>();
    } catch (const nlohmann::json::exception&) {
      throw std::invalid_argument(d.ref + ": an axis of its meta.json \"grid\" lacks name, lo, hi or cells");
    }
    if (!(x.cells >= 1 && std::isfinite(x.lo) && std::isfinite(x.hi) && x.hi > x.lo))
      throw std::invalid_argument(d.ref + ": axis " + x.name + " of its meta.json \"grid\" is empty");
    axes.push_back(x);
  }
  return axes;
}

std::string axis_title(const Axis& a, const std::string& model) {
  if (a.direction.empty()) return axis_label(a.name, model);
  std::string s = a.name + ": offset along (";
  for (std::size_t i = 0; i < a.direction.size(); ++i) s += (i ? ", " : "") + format_g(a.direction[i], 4);
  return s + ")";
}

// gnuplot functions: the colour of attractor k and of the other labels.
std::string colour_functions() {
  std::ostringstream s;
  s << "attractor_rgb(k) = ";
  for (long k = 1; k <= kAttractorColours; ++k)
    s << "(int(k) - 1) % " << kAttractorColours << " == " << (k - 1) << " ? " << rgb_value(attractor_colour(k)) << " : ";
  s << rgb_value(attractor_colour(1)) << "\n";
  s << "label_rgb(l) = ";
  for (const char* l : {"walking", "fell", "outside", "invalid"})
    s << "l eq '" << l << "' ? " << rgb_value(basin_label_colour(l)) << " : ";
  s << rgb_value("#FFFFFF") << "\n";
  return s.str();
}

std::string pct(long n, long total) { return format_g(100.0 * static_cast<double>(n) / static_cast<double>(std::max(1L, total)), 3) + " %"; }

// Expressions of the grid coordinates of an attractor CSV's points: the section coordinates
// themselves, or (direction mode) their least-squares offsets along the directions from the base.
std::vector<std::string> attractor_coordinates(const FigureData& cells, const std::vector<Axis>& axes) {
  std::vector<std::string> out;
  const bool directions = !axes[0].direction.empty();
  if (!directions) {
    for (const auto& a : axes) out.push_back(gp_col(a.name));
    return out;
  }
  const nlohmann::json& g = cells.meta["grid"];
  if (!g.contains("base") || !g.contains("section_names")) return out;
  const auto base = g["base"].get<std::vector<double>>();
  const auto names = g["section_names"].get<std::vector<std::string>>();
  const Eigen::Index n = static_cast<Eigen::Index>(base.size());
  Eigen::MatrixXd D(n, static_cast<Eigen::Index>(axes.size()));
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (axes[k].direction.size() != base.size()) return {};
    for (Eigen::Index i = 0; i < n; ++i) D(i, static_cast<Eigen::Index>(k)) = axes[k].direction[static_cast<std::size_t>(i)];
  }
  const Eigen::MatrixXd P = D.completeOrthogonalDecomposition().pseudoInverse();
  for (Eigen::Index k = 0; k < P.rows(); ++k) {
    std::string e = "(";
    for (Eigen::Index i = 0; i < n; ++i)
      e += (i ? " + " : "") + gp_num(P(k, i)) + " * (" + gp_col(names[static_cast<std::size_t>(i)]) + " - (" +
           gp_num(base[static_cast<std::size_t>(i)]) + "))";
    out.push_back(e + ")");
  }
  return out;
}

// The cells drawn: all of a 1- or 2-axis map; the middle layer of a 3-axis box; and how many of
// them each attractor and each other label has.
struct DrawnCells {
  long nx = 1, ny = 1, mid = 0;
  std::vector<std::size_t> rows;  // of the cell table
  bool block = false;             // one block of rows, first axis fastest (as saunter writes it)
  std::map<long, long> per_attractor;
  std::map<std::string, long> per_label;
  long total() const { return static_cast<long>(rows.size()); }
};

DrawnCells drawn_cells(const FigureData& d, const std::vector<Axis>& axes) {
  const int dim = static_cast<int>(axes.size());
  DrawnCells c;
  c.nx = axes[0].cells;
  c.ny = dim > 1 ? axes[1].cells : 1;
  c.mid = dim > 2 ? axes[2].cells / 2 : 0;
  for (std::size_t i = 0; i < d.table.size(); ++i)
    if (dim < 3 || d.table.number(i, "iz") == static_cast<double>(c.mid)) c.rows.push_back(i);
  // rgbimage needs the layer as one block of rows, first axis fastest (as saunter writes it).
  c.block = c.nx >= 2 && c.ny >= 2 && c.total() == c.nx * c.ny;
  for (std::size_t j = 0; c.block && j < c.rows.size(); ++j) {
    c.block = c.rows[j] == c.rows[0] + j &&
              d.table.number(c.rows[j], "ix") == static_cast<double>(static_cast<long>(j) % c.nx) &&
              d.table.number(c.rows[j], "iy") == static_cast<double>(static_cast<long>(j) / c.nx);
  }
  for (std::size_t i : c.rows) {
    const std::string& l = d.table.at(i, "label");
    if (l == "converged") {
      if (auto a = d.table.number(i, "attractor")) ++c.per_attractor[std::lround(*a)];
    } else {
      ++c.per_label[l];
    }
  }
  return c;
}

// The period of each attractor by its id, from the attractor CSV beside the map (if there is one).
std::map<long, long> attractor_periods(const FigureData* att) {
  std::map<long, long> periods;
  if (!att) return periods;
  for (std::size_t i = 0; i < att->table.size(); ++i) {
    const auto id = att->table.number(i, "attractor");
    const auto p = att->table.number(i, "period");
    if (id && p) periods[std::lround(*id)] = std::lround(*p);
  }
  return periods;
}

// "basin of attraction at slope S rad, method, N1 × N2 cells"; on rough ground (meta.json's
// labelling by survival) "survival over K steps on T at slope S rad, ...".
std::string map_title(const FigureData& d, const std::vector<Axis>& axes) {
  std::string what = "basin of attraction";
  const nlohmann::json& lab = d.meta.contains("labelling") ? d.meta["labelling"] : nlohmann::json();
  if (lab.is_object() && lab.value("by", "") == "survival" && d.meta.contains("terrain") &&
      d.meta["terrain"].is_object() && d.meta["terrain"].value("spec", "") != "") {
    what = "survival";
    if (lab.contains("steps") && lab["steps"].is_number_integer())
      what += " over " + std::to_string(lab["steps"].get<long>()) + " steps";
    what += " on " + d.meta["terrain"]["spec"].get<std::string>();
  }
  if (d.meta.contains("slope") && d.meta["slope"].is_number())
    what += " at slope " + format_g(d.meta["slope"].get<double>(), 6) + " rad";
  if (d.meta.contains("method") && d.meta["method"].is_string()) what += ", " + d.meta["method"].get<std::string>();
  what += ", " + std::to_string(axes[0].cells);
  for (std::size_t k = 1; k < axes.size(); ++k) what += " × " + std::to_string(axes[k].cells);
  what += " cells";
  return what;
}

// "; middle layer θ̇₂ = 0.391 rad/s (3 of 5)": the layer's value with its unit.
std::string middle_layer_title(const Axis& z, long mid, const std::string& model) {
  const std::string label = axis_title(z, model);  // "θ̇₂ [rad/s]"
  const auto open = label.find(" [");
  const std::string unit = open == std::string::npos ? "" : " " + label.substr(open + 2, label.size() - open - 3);
  return "; middle layer " + (open == std::string::npos ? z.name : label.substr(0, open)) + " = " +
         format_g(z.centre(mid), 4) + unit + " (" + std::to_string(mid + 1) + " of " + std::to_string(z.cells) + ")";
}

// Ranges, labels and tics of the map, its cells square.
std::string map_axes(const std::vector<Axis>& axes, const std::string& model, const DrawnCells& c) {
  const int dim = static_cast<int>(axes.size());
  std::ostringstream s;
  s << "set xrange [" << gp_num(axes[0].lo) << ":" << gp_num(axes[0].hi) << "]\n";
  if (dim > 1) s << "set yrange [" << gp_num(axes[1].lo) << ":" << gp_num(axes[1].hi) << "]\n";
  else s << "set yrange [0:1]\n";
  s << "set xlabel " << gp_str(axis_title(axes[0], model)) << "\n";
  s << "set ylabel " << gp_str(dim > 1 ? axis_title(axes[1], model) : "") << "\n";
  s << "set tics out\nunset grid\n";
  if (dim == 1) s << "unset ytics\n";
  s << "set size ratio " << format_g(dim > 1 ? static_cast<double>(c.ny) / static_cast<double>(c.nx) : 0.12, 6)
    << "   # square cells\n";
  return s.str();
}

// The clause that draws the cells (one image pixel per cell when the rows allow it, else a filled
// rectangle per cell), after its comment line in `s`.
std::string cells_clause(std::ostringstream& s, const FigureData& d, const std::vector<Axis>& axes,
                         const DrawnCells& c) {
  const int dim = static_cast<int>(axes.size());
  const std::string x = "(" + gp_num(axes[0].lo) + " + (" + gp_col("ix") + " + 0.5) * " + gp_num(axes[0].width()) + ")";
  const std::string y =
      dim > 1 ? "(" + gp_num(axes[1].lo) + " + (" + gp_col("iy") + " + 0.5) * " + gp_num(axes[1].width()) + ")" : "(0.5)";
  // The colour of a row's cell, computed once per row (attractor is read only on converged rows: it
  // is empty on the others, and gnuplot skips a row when an empty field is read).
  const std::string colour = "(cell_rgb = strcol('label') eq 'converged' ? attractor_rgb(" + gp_col("attractor") +
                             ") : label_rgb(strcol('label')), int(cell_rgb) / 65536)";
  if (c.block) {
    s << "\n# one image pixel per cell" << (dim > 2 ? " (rows of the middle layer only)" : "") << "\n";
    std::string every = dim > 2 ? " every ::" + std::to_string(c.rows.front()) + "::" + std::to_string(c.rows.back()) : "";
    return d.var + every + " using " + x + ":" + y + ":" + colour +
           ":(int(cell_rgb) / 256 % 256):(int(cell_rgb) % 256) with rgbimage notitle";
  }
  s << "\n# one filled rectangle per cell\n";
  const std::string layer = dim > 2 ? gp_col("iz") + " == " + std::to_string(c.mid) + " ? " : "";
  return d.var + " using " + x + ":" + (layer.empty() ? y : "(" + layer + y + " : NaN)") + ":(" +
         gp_num(axes[0].width() / 2) + "):(" + gp_num(dim > 1 ? axes[1].width() / 2 : 0.5) + "):" +
         colour.substr(0, colour.rfind(',')) + ", cell_rgb)" +
         " with boxxyerror fs solid 1.0 noborder lc rgb variable notitle";
}

// The key's entries: each attractor (with its period if known), then the other labels drawn, each
// with its share of the cells.
std::vector<std::string> key_entries(const DrawnCells& c, const std::map<long, long>& periods) {
  std::vector<std::string> clauses;
  for (const auto& [k, n] : c.per_attractor) {
    std::string t = "attractor " + std::to_string(k);
    if (auto p = periods.find(k); p != periods.end()) t += " (period " + std::to_string(p->second) + ")";
    clauses.push_back("keyentry with boxes fs solid 1.0 border lc rgb '#000000' fc rgb " + gp_str(attractor_colour(k)) +
                      " title " + gp_str(t + ": " + pct(n, c.total())));
  }
  for (const char* l : {"walking", "fell", "outside", "invalid"})
    if (auto it = c.per_label.find(l); it != c.per_label.end())
      clauses.push_back("keyentry with boxes fs solid 1.0 border lc rgb '#000000' fc rgb " +
                        gp_str(basin_label_colour(l)) + " title " + gp_str(std::string(l) + ": " + pct(it->second, c.total())));
  return clauses;
}

// The gaits over the map: the attractors' orbit points, when their grid coordinates are known.
void add_gait_clauses(std::ostringstream& s, std::vector<std::string>& clauses, const FigureData& d,
                      const FigureData& att, const std::vector<Axis>& axes) {
  const int dim = static_cast<int>(axes.size());
  const std::vector<std::string> c = attractor_coordinates(d, axes);
  bool have = static_cast<int>(c.size()) == dim;
  for (int k = 0; have && k < dim && axes[0].direction.empty(); ++k) have = att.table.has(axes[static_cast<std::size_t>(k)].name);
  if (!have) return;
  const nlohmann::json& g = d.meta["grid"];
  const bool projected = !g.contains("section_names") || g["section_names"].size() > static_cast<std::size_t>(dim);
  s << "# the gaits: the attractors' orbit points" << (projected ? " (projected onto the map)" : "") << "\n";
  const std::string ax = "(" + c[0] + "):(" + (dim > 1 ? c[1] : std::string("0.5")) + ")";
  clauses.push_back(att.var + " using " + ax + " with points pt 7 ps 1.6 lc rgb '#FFFFFF' notitle");
  clauses.push_back(att.var + " using " + ax + " with points pt 6 ps 1.6 lw 2 lc rgb '#000000' title 'gait (orbit points)'");
}

// The rows of the key below the map, so that the map has the width of the canvas (984 px): entries
// side by side as they fit (about 8.6 px a character plus the sample).
std::size_t key_rows(const std::vector<std::string>& clauses) {
  std::size_t key_chars = 0, entries = 0;
  for (const auto& c : clauses)
    if (const auto at = c.find(" title '"); at != std::string::npos)
      key_chars = std::max(key_chars, c.size() - at - 9), ++entries;
  const auto per_row = std::max<std::size_t>(1, static_cast<std::size_t>(880.0 / (8.6 * static_cast<double>(key_chars) + 90.0)));
  return (entries + per_row - 1) / per_row;
}

}  // namespace

Figure basin_cells_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  require_column(d, "label", r.kind);
  require_column(d, "attractor", r.kind);
  const std::vector<Axis> axes = grid_axes(d);
  const int dim = static_cast<int>(axes.size());
  static const char* index_col[] = {"ix", "iy", "iz"};
  for (int k = 0; k < dim; ++k) require_column(d, index_col[k], r.kind);
  const DrawnCells c = drawn_cells(d, axes);
  const FigureData* att = nullptr;
  if (auto it = r.beside.find("basin_attractors"); it != r.beside.end()) att = &it->second;

  std::ostringstream s;
  std::string what = map_title(d, axes);
  Figure f;
  if (dim > 2) {
    f.note = "the middle layer (" + std::to_string(c.mid + 1) + " of " + std::to_string(axes[2].cells) + ") of the 3-axis box";
    what += middle_layer_title(axes[2], c.mid, r.model);
  }
  s << title_line(r, what);
  s << colour_functions();
  s << "cell_rgb = 0\n";
  s << map_axes(axes, r.model, c);
  std::vector<std::string> clauses{cells_clause(s, d, axes, c)};
  for (std::string& k : key_entries(c, attractor_periods(att))) clauses.push_back(std::move(k));
  if (att && att->table.size() > 0) add_gait_clauses(s, clauses, d, *att, axes);
  const std::size_t rows = key_rows(clauses);
  s << "set key outside bottom center horizontal spacing 1.2\nset bmargin " << 5 + rows << "\n";
  s << plot_command(clauses);
  f.body = s.str();
  f.scale = 1.2;
  // The canvas follows the map's shape: the map about 840 px wide (at most 640 px high), the title
  // about 100 px, the x axis 60 px and each row of the key 25 px.
  const double ratio = dim > 1 ? static_cast<double>(c.ny) / static_cast<double>(c.nx) : 0.12;
  const double height = std::min(640.0, 840.0 * ratio) + 180.0 + 25.0 * static_cast<double>(rows);
  f.aspect = std::max(320.0, height) / 984.0;
  return f;
}

Figure basin_attractors_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  require_column(d, "attractor", r.kind);
  const std::vector<std::string> coords = section_columns(d.table);
  if (coords.empty()) throw std::invalid_argument(d.ref + ": has no section-state columns (theta1, theta, omega, ...)");
  const std::string x = coords.size() > 1 ? coords[0] : "attractor";
  const std::string y = coords.size() > 1 ? coords[1] : coords[0];
  std::ostringstream s;
  std::string what = "attractors of the basin map";
  if (d.meta.contains("slope") && d.meta["slope"].is_number())
    what += " at slope " + format_g(d.meta["slope"].get<double>(), 6) + " rad";
  s << title_line(r, what);
  s << "set xlabel " << gp_str(x == "attractor" ? "attractor" : axis_label(x, r.model)) << "\n";
  s << "set ylabel " << gp_str(axis_label(y, r.model)) << "\n";
  s << "set offsets graph 0.1, graph 0.1, graph 0.1, graph 0.1\n";
  std::vector<std::string> clauses;
  for (const auto& id : d.table.distinct("attractor")) {
    std::string t = "attractor " + id;
    for (std::size_t i = 0; i < d.table.size(); ++i)
      if (d.table.at(i, "attractor") == id && !d.table.at(i, "period").empty()) {
        t += " (period " + d.table.at(i, "period") + ")";
        break;
      }
    const long kid = std::lround(std::stod(id));
    clauses.push_back(d.var + " using (" + gp_col(x) + "):(" + gp_col("attractor") + " == " + id + " ? " + gp_col(y) +
                      " : NaN) with points pt 7 ps 2 lc rgb " + gp_str(attractor_colour(kid)) + " title " + gp_str(t));
  }
  if (clauses.empty()) {
    s << "set label 'no attractor in this file' at graph 0.5, graph 0.5 center\nunset key\n";
    clauses.push_back("[0:1] [0:1] NaN notitle");
  }
  s << plot_with_key_below(clauses);
  Figure f;
  f.body = s.str();
  return f;
}

Figure basin_sweep_figure(const FigureRequest& r) {
  const FigureData& d = r.data;
  for (const char* c : {"slope", "outcome", "fraction"}) require_column(d, c, r.kind);
  std::ostringstream s;
  s << title_line(r, "basin size over slope");
  s << slope_xrange(d.meta, 0.03);
  s << "set xlabel " << gp_str(axis_label("slope", r.model)) << "\n";
  std::string of = "basin fraction";
  if (d.meta.contains("fraction_of") && d.meta["fraction_of"].is_string())
    of += " (of the " + d.meta["fraction_of"].get<std::string>() + ")";
  s << "set ylabel " << gp_str(of) << "\n";
  s << "set yrange [0:1.06]\n";
  s << "# rows of one outcome are interleaved with the others: 'smooth unique' joins each outcome's points\n";
  std::vector<std::string> clauses;
  const std::string sx = "(" + gp_col("slope") + "):(";
  // One curve per attractor branch (attractors of neighbouring slopes continued into each other).
  std::set<long> branches;
  std::map<long, std::set<long>> periods;
  for (std::size_t i = 0; i < d.table.size(); ++i)
    if (d.table.at(i, "outcome") == "converged")
      if (auto b = d.table.number(i, "branch")) {
        branches.insert(std::lround(*b));
        if (auto p = d.table.number(i, "period")) periods[std::lround(*b)].insert(std::lround(*p));
      }
  for (long b : branches) {
    std::string t = "branch " + std::to_string(b);
    if (!periods[b].empty()) {
      t += " (period ";
      bool first = true;
      for (long p : periods[b]) t += (first ? "" : ", ") + std::to_string(p), first = false;
      t += ")";
    }
    clauses.push_back(d.var + " using " + sx + "strcol('outcome') eq 'converged' && " + gp_col("branch") +
                      " == " + std::to_string(b) + " ? " + gp_col("fraction") +
                      " : NaN) smooth unique with linespoints pt 7 ps 1 lw 2.5 lc rgb " + gp_str(attractor_colour(b)) +
                      " title " + gp_str(t));
  }
  struct Other {
    const char* outcome;
    const char* style;
  };
  static const Other others[] = {{"walking", "dt 4 lw 2 lc rgb '#000000'"},
                                 {"fell", "dt 2 lw 2 lc rgb '#7F7F7F'"},
                                 {"outside", "dt 3 lw 2 lc rgb '#7F7F7F'"},
                                 {"invalid", "dt 3 lw 2 lc rgb '#000000'"}};
  for (const auto& o : others) {
    bool nonzero = false;
    for (std::size_t i = 0; i < d.table.size(); ++i)
      nonzero = nonzero || (d.table.at(i, "outcome") == o.outcome && d.table.number(i, "fraction").value_or(0) > 0);
    if (nonzero)
      clauses.push_back(d.var + " using " + sx + "strcol('outcome') eq '" + o.outcome + "' ? " + gp_col("fraction") +
                        " : NaN) smooth unique with linespoints pt 6 ps 0.9 " + o.style + " title '" + o.outcome + "'");
  }
  if (clauses.empty()) clauses.push_back("NaN notitle");
  s << plot_with_key_below(clauses);
  Figure f;
  f.body = s.str();
  return f;
}

}  // namespace saunter::app::detail
