#pragma once
/// The seed paper's comparison of closed loops, per controller and slope: is there a stable
/// period-1 gait, how stable, how large its basin on a standard slice, how fast it is reached from
/// Table 3 states a and b, and what it costs.
#include <optional>
#include <string>
#include <vector>

#include "saunter/analysis/fixed_point.hpp"

namespace saunter::analysis {

struct ComparisonOptions {
  std::vector<std::string> controllers{"passive"};  ///< --controller specs (analysis::make_closed_loop)
  double slope_min = 0.02, slope_max = 0.16;
  int slopes = 8;                 ///< >= 1 (one slope: slope_min)
  int basin_cells = 30;           ///< per axis of the standard slice (0: no basin)
  long basin_steps = 40;
  long walk_steps = 100;          ///< from the Table 3 states
  double convergence_tol = 1e-6;
  int threads = 0;
  std::uint64_t seed = 1;         ///< of the fixed-point searches
  void validate() const;
};

struct ComparisonRow {
  std::string controller;   ///< the spec
  std::string resolved;     ///< the controller's own name (e.g. the tuned energy gain)
  double slope = 0.0;
  std::string status;       ///< "ok", or why the controller could not be built at this slope
  bool gait = false;        ///< a period-1 gait exists
  bool stable = false;
  double spectral_radius = NAN;
  StateVector gait_state;
  double gait_period = NAN, step_length = NAN;
  double u_rms = NAN;            ///< sqrt(integral u^2 dt / T) on the gait [N m]
  double cost_of_transport = NAN;  ///< |actuator work| / (m_total g step length) per step on the gait
  double basin_fraction = NAN;   ///< converged-to-the-gait share of the standard slice
  long steps_a = -1, steps_b = -1; ///< steps to converge from Table 3 a / b (-1: did not converge)
  std::string outcome_a, outcome_b;  ///< "converged", "walking", or the fall reason
};

/// The standard slice for a slope: theta1 and dtheta1 (the first two section coordinates) around
/// the passive period-1 gait of that slope (the search's most stable one), +-40% and +-40% of
/// their values, the remaining coordinates at the gait. The same slice for every controller.
std::vector<ComparisonRow> compare_controllers(const ModelPtr& model, const IntegratorOptions& iopt,
                                               const ComparisonOptions& opt);

}  // namespace saunter::analysis
