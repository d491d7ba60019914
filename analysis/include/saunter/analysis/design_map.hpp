#pragma once
/// A design map: the period-doubling, fold and torus curves of a passive gait in the plane of the
/// slope and a second model parameter, each started from a special point that continue_in_slope
/// finds at the base parameter value, with their codimension-two points.
#include <string>
#include <vector>

#include "saunter/analysis/bifurcation_curve.hpp"
#include "saunter/analysis/continuation.hpp"

namespace saunter::analysis {

struct DesignMapOptions {
  ContinuationOptions continuation;  ///< the one-parameter run at the base value (its slope range too)
  CurveOptions curve;                ///< the curves (its period is set per start point)
  /// Parameter values to run the one-parameter search at (empty: the base model's own value).
  /// Curves of one kind do not always connect (a PD curve ends at a 1:2 resonance where a torus
  /// curve starts), so a map over a wide range may need a start on each.
  std::vector<double> start_values;
  int threads = 1;                   ///< curves run in parallel; results do not depend on it
  void validate() const;
};

struct DesignMap {
  struct Start {
    double param = 0.0;         ///< the parameter's value of this one-parameter run
    ContinuationResult result;  ///< its branches and special points
  };
  std::vector<Start> starts;                ///< the one-parameter runs the curves start from
  double base_param = 0.0;                  ///< the parameter's value in the base model
  std::vector<BifurcationCurve> curves;     ///< in the order of the special points they start from
  std::vector<Codim2Point> codim2;          ///< by curve, in order along it
  /// Special points of the start run not followed, and why (e.g. already on an earlier curve).
  std::vector<std::string> skipped;
};

/// One row of the stability chart: the stable slope interval of the period-1 gait at one value of
/// the parameter, read from the map's curves.
struct StabilityChartRow {
  double param = 0.0;
  /// The map's lower slope end if the period-1 gait there is stable (Newton and its multipliers),
  /// else NaN.
  double stable_min = 0.0;
  /// The lowest slope above stable_min where a period-1 curve crosses this parameter value with
  /// the other multipliers inside the unit circle (the first loss of stability), else NaN.
  double stable_max = 0.0;
  std::string bound;  ///< the type of that curve ("" if none)
  int curve = 0;      ///< and its id (0 if none)
};

/// The chart at `count` >= 2 parameter values evenly over the map's range. Only the curves the map
/// followed bound it: a loss of stability on a curve it did not follow is not seen.
std::vector<StabilityChartRow> stability_chart(const DesignMap& map, const ModelPtr& base, const IntegratorOptions& iopt,
                                               const StateVector& start, const DesignMapOptions& opt, int count);

/// Runs continue_in_slope from `start` at `slope0` on the base model (passive), or on the model
/// moved to each of opt.start_values, then follows the curve through each period-doubling, fold
/// and torus point found (one already on an earlier curve is skipped).
DesignMap design_map(const ModelPtr& base, const IntegratorOptions& iopt, const StateVector& start, double slope0,
                     const DesignMapOptions& opt);

}  // namespace saunter::analysis
