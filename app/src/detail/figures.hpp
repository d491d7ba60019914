#pragma once
// The standard figure of each kind of CSV saunter writes, as the body of a gnuplot script that
// reads the CSV (and the files beside it that the figure uses) by column name.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "csv_table.hpp"

namespace saunter::app::detail {

/// One CSV the script reads.
struct FigureData {
  std::string var;   ///< the gnuplot variable holding its name ("datafile", "summaryfile", ...)
  std::string ref;   ///< its name as the script's folder sees it
  CsvTable table;
  nlohmann::json meta;
};

struct FigureRequest {
  std::string kind;                           ///< meta.json "kind" of the CSV
  FigureData data;                            ///< the CSV plotted
  std::map<std::string, FigureData> beside;   ///< files beside it the figure uses, by kind
  std::string model;                          ///< model name (units), "" if not recorded
  std::string controller;                     ///< controller name, "" if not recorded
};

struct Figure {
  int rows = 1, cols = 1;   ///< panels (multiplot layout)
  std::string body;         ///< gnuplot commands after the common preamble (terminal, CSV format)
  std::string note;         ///< what the reader should know (e.g. "the middle layer of 5")
  double scale = 1;         ///< of the default canvas (a basin map needs more room than a curve)
  double aspect = 0;        ///< height / width of the canvas if > 0 (a map of cells fits its shape)
};

/// A file beside a CSV that the figure of its kind uses: its kind, and the meta.json field of the
/// CSV that names it (when there is one).
struct Companion {
  std::string kind, meta_field, var;
};

/// The kinds that have a figure, in the order of the docs.
const std::vector<std::string>& figure_kinds();
/// The companions of a kind (orbit_diagram: its orbit_summary; branches: special_points;
/// basin_cells: basin_attractors).
std::vector<Companion> figure_companions(const std::string& kind);
/// The figure of `r.kind` (one of figure_kinds()). Throws std::invalid_argument naming the file if
/// its columns do not allow the figure (a column the figure needs is missing).
Figure make_figure(const FigureRequest& r);

// ---- shared by the figure builders (figures_*.cpp) ------------------------------------------

/// The section coordinates among the CSV's columns, in their order ("theta1", "dtheta1", ...).
std::vector<std::string> section_columns(const CsvTable& t);
/// Throws std::invalid_argument naming the file unless it has `column`.
void require_column(const FigureData& d, const std::string& column, const std::string& kind);
/// "arc-foot, passive" (what is known of the model and controller), "" if nothing.
std::string subject(const FigureRequest& r);
/// The title: the subject, then what the figure shows (on a second line when long).
std::string figure_title(const FigureRequest& r, const std::string& what);
/// The title of a one-panel figure (centred on the canvas).
std::string title_line(const FigureRequest& r, const std::string& what);
/// "set multiplot layout rows,1 title ..." with the same left and right margins on every panel so
/// that stacked axes line up, and room on the right for keys outside the panels with entries `keys`.
/// `left`: the left margin (screen fraction), wider when the y tics are words; `canvas`: the
/// canvas width in pixels at the default size (820, or 984 for a figure of scale 1.2).
std::string stacked_panels(const FigureRequest& r, int rows, const std::string& what,
                           const std::vector<std::string>& keys, double left = 0.13, double canvas = 820);

/// "set xrange [lo:hi]" from meta.json's slope_min and slope_max, widened by `pad` of the range on
/// each side (so that symbols at the ends are not cut by the border); "set autoscale x" without them.
std::string slope_xrange(const nlohmann::json& meta, double pad = 0);
/// "plot c1, \\ c2, ...\n" ("plot NaN notitle" for none).
std::string plot_command(const std::vector<std::string>& clauses);
/// The key below the plot, with a bottom margin that leaves room for its rows and the x label
/// (gnuplot 5.4 lets a key of several rows overlap the x label), then the plot command.
std::string plot_with_key_below(const std::vector<std::string>& clauses);

Figure steps_figure(const FigureRequest& r);
Figure trajectory_figure(const FigureRequest& r);
Figure fixed_points_figure(const FigureRequest& r);
Figure orbit_diagram_figure(const FigureRequest& r);
Figure orbit_summary_figure(const FigureRequest& r);
Figure branches_figure(const FigureRequest& r);
Figure basin_cells_figure(const FigureRequest& r);
Figure basin_attractors_figure(const FigureRequest& r);
Figure basin_sweep_figure(const FigureRequest& r);
Figure comparison_figure(const FigureRequest& r);
Figure evaluation_figure(const FigureRequest& r);
Figure learning_curve_figure(const FigureRequest& r);
Figure study_curves_figure(const FigureRequest& r);
Figure study_summary_figure(const FigureRequest& r);
Figure study_statistics_figure(const FigureRequest& r);
Figure study_profiles_figure(const FigureRequest& r);
Figure study_curve_statistics_figure(const FigureRequest& r);
Figure mfpt_figure(const FigureRequest& r);
Figure qsd_figure(const FigureRequest& r);
Figure design_curves_figure(const FigureRequest& r);
Figure design_codim2_figure(const FigureRequest& r);
Figure design_chart_figure(const FigureRequest& r);

}  // namespace saunter::app::detail
