#pragma once
/// Job `design-map`: the period-doubling, fold and torus curves of a passive gait in the plane of
/// the slope and a second model parameter (or a linear relation of parameters), from the special
/// points `continue` finds at the model's own parameter value, with their codimension-two points
/// (docs/design.md).
#include <optional>
#include <string>

#include "saunter/analysis/design_map.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"

namespace saunter::app {

struct DesignMapOptions {
  ModelSpec model;
  /// The second parameter: a name, or a relation "r,l2:-1,l1:-1" (the first name is reported; the
  /// others move by their weight per unit of it).
  std::string parameter = "r";
  std::optional<double> param_min, param_max;  ///< range of the parameter; default: its value x [0.5, 1.5]
  std::optional<double> slope_min, slope_max;  ///< [rad]; default per model (as continue)
  std::optional<double> slope;                 ///< start slope of the one-parameter run [rad]
  std::string guess;                           ///< start guess; "": a seeded search (as continue)
  /// Parameter values where the one-parameter run looks for start points (empty: the model's own).
  std::vector<double> start_values;
  int period = 1;                              ///< period of the start gait
  int max_period = 1;                          ///< curves of the period-doubled gaits up to this period too
  unsigned long long seed = 1;
  double step = 1e-2;                          ///< initial arclength step of the curves
  double max_step = 2e-2;                      ///< largest arclength step of the curves
  /// Step along the critical eigenvector of the differences that give the PD normal-form coefficient.
  double normal_form_step = 1e-3;
  std::string out = "curves.csv";              ///< curve points CSV
  std::string codim2 = "codim2.csv";           ///< codimension-two points CSV
  std::string chart = "stability_chart.csv";   ///< stable slope interval of the period-1 gait per parameter value
  int chart_points = 51;                       ///< parameter values of the chart, evenly over the range

  /// Every option's range (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `design-map`, for every front end.
const OptionSpec<DesignMapOptions>& design_map_options_spec();

class DesignMapResult final : public JobResult {
 public:
  DesignMapOptions options;
  ModelPtr model;
  analysis::DesignMapOptions analysis;  ///< as resolved
  double start_slope = 0.0;
  std::string start_source;  ///< "" if no start gait was found
  analysis::DesignMap map;
  std::vector<analysis::StabilityChartRow> chart;
  nlohmann::json meta;

  ResultTable curves_table() const;
  ResultTable codim2_table() const;
  /// parameter, stable_min, stable_max, width, bound, curve.
  ResultTable chart_table() const;
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

DesignMapResult run_design_map(const DesignMapOptions& options, const RunContext& ctx);

}  // namespace saunter::app
