#pragma once
/// A design map: the period-doubling, fold and torus curves of a passive gait in the plane of the
/// slope and a second model parameter, each started from a special point that continue_in_slope
/// finds at the base parameter value, with their codimension-two points.
#include <vector>

#include "saunter/analysis/bifurcation_curve.hpp"
#include "saunter/analysis/continuation.hpp"

namespace saunter::analysis {

struct DesignMapOptions {
  ContinuationOptions continuation;  ///< the one-parameter run at the base value (its slope range too)
  CurveOptions curve;                ///< the curves (its period is set per start point)
  int threads = 1;                   ///< curves run in parallel; results do not depend on it
  void validate() const;
};

struct DesignMap {
  ContinuationResult start;                 ///< the one-parameter run the curves start from
  double base_param = 0.0;                  ///< the parameter's value there
  std::vector<BifurcationCurve> curves;     ///< in the order of the special points they start from
  std::vector<Codim2Point> codim2;          ///< by curve, in order along it
  /// Special points of the start run not followed, and why (e.g. already on an earlier curve).
  std::vector<std::string> skipped;
};

/// Runs continue_in_slope from `start` at `slope0` on the base model (passive), then follows the
/// curve through each of its period-doubling, fold and torus points.
DesignMap design_map(const ModelPtr& base, const IntegratorOptions& iopt, const StateVector& start, double slope0,
                     const DesignMapOptions& opt);

}  // namespace saunter::analysis
