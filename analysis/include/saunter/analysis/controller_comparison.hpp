#pragma once
/// The seed paper's comparison of closed loops, per controller and slope: is there a stable
/// period-1 gait, how stable, how large its basin on a standard slice, how fast it is reached from
/// Table 3 states a and b, and what it costs.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/analysis/walk_terrain.hpp"
#include "saunter/util/item_distributor.hpp"

namespace saunter::analysis {

struct ComparisonOptions {
  std::vector<std::string> controllers{"passive"};  ///< --controller specs (analysis::make_closed_loop)
  double slope_min = 0.02, slope_max = 0.16;
  int slopes = 8;                 ///< >= 1 (one slope: slope_min)
  int basin_cells = 30;           ///< per axis of the standard slice (0: no basin)
  long basin_steps = 40;
  long walk_steps = 100;          ///< from the Table 3 states and the perturbed starts
  double convergence_tol = 1e-6;
  /// Perturbed starts per slope whose walks (with those from Table 3 a and b) measure the effort
  /// of the transient, where a controller works (on its gait energy shaping does nothing).
  int effort_starts = 10;
  double perturbation = 0.2;      ///< relative, per coordinate, of those starts (around the passive gait)
  int threads = 0;
  std::uint64_t seed = 1;         ///< of the fixed-point searches and the perturbed starts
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
  double gait_u_rms = NAN;           ///< sqrt(integral u^2 dt / T) on the gait [N m]
  double gait_cost_of_transport = NAN;  ///< |actuator work| / (m_total g step length) per step on the gait
  /// Over every step walked from Table 3 a, b and the perturbed starts: sqrt(sum integral u^2 dt /
  /// sum T) [N m], and the mechanical cost of transport sum |actuator work per step| /
  /// (m_total g sum step length); NaN if no step was walked.
  double walk_u_rms = NAN, walk_cost_of_transport = NAN;
  long walk_steps_walked = 0;        ///< the steps those figures are over
  int starts_walked = 0;             ///< perturbed starts that walked all walk_steps
  double basin_fraction = NAN;   ///< converged-to-the-gait share of the standard slice
  long steps_a = -1, steps_b = -1; ///< steps to converge from Table 3 a / b (-1: did not converge)
  std::string outcome_a, outcome_b;  ///< "converged", "walking", or the fall reason
  /// One word on what the row means, so that a stable gait nobody reaches is not read as a success:
  /// "no gait", "unstable", "stable, empty basin" (no cell of the slice reaches it), "stable, falls
  /// from a and b" (both Table 3 walks fall), or "stable".
  std::string assessment;
};

/// Called once per finished row (controller and slope).
using ComparisonProgress = std::function<void()>;

/// The rows of one slope of the grid, one per controller in the order given.
struct SlopeComparison {
  int index = 0;  ///< on the slope grid
  double slope = 0.0;
  std::vector<ComparisonRow> rows;
};

/// Slope k of the grid (slopes == 1: slope_min).
double comparison_slope(const ComparisonOptions& opt, int k);

/// The rows of slope k (one per controller). The standard slice for a slope: theta1 and dtheta1
/// (the first two section coordinates) around the passive period-1 gait of that slope (the
/// search's most stable one), +-40% and +-40% of their values, the remaining coordinates at the
/// gait. The same slice for every controller. `basin_threads` runs the slice's map.
/// `terrain`: the ground of the walks from Table 3 a, b and the perturbed starts (walk w of slope k,
/// w = 0 for a, 1 for b, 2 + j for start j, on stream k (2 + effort_starts) + w, the same for every
/// controller); the gait, its multipliers and the basin slice stay on the flat slope.
SlopeComparison compare_at_slope(const ModelPtr& model, const IntegratorOptions& iopt, const ComparisonOptions& opt,
                                 int k, int basin_threads, const ComparisonProgress& on_row = {},
                                 const WalkTerrain& terrain = {});

struct ComparisonHooks {
  /// Once it reads true no further slope starts; the slopes running finish (and are kept).
  const std::atomic<bool>* stop = nullptr;
  /// Shares the slopes over processes (MPI ranks); every process calls compare_controllers alike.
  ItemDistributor* distributor = nullptr;
  /// Per finished row, from one thread at a time.
  ComparisonProgress on_row;
  /// Per finished slope (a checkpoint keeps it), from one thread at a time.
  std::function<void(const SlopeComparison&)> on_slope_done;
};

/// Every slope of the grid, `opt.threads` slopes at a time (each slope's rows do not depend on
/// the others, so neither thread nor process counts change a number). `finished` are slopes of an
/// earlier run of the same options (a checkpoint), kept as they are. Returns the finished slopes in
/// grid order: all of them unless stopped (then `finished` and the slopes that ran). `terrain`: the
/// ground of the walks (compare_at_slope).
std::vector<SlopeComparison> compare_controllers(const ModelPtr& model, const IntegratorOptions& iopt,
                                                 const ComparisonOptions& opt, std::vector<SlopeComparison> finished,
                                                 const ComparisonHooks& hooks, const WalkTerrain& terrain = {});

/// All rows of the grid, slope by slope.
std::vector<ComparisonRow> compare_controllers(const ModelPtr& model, const IntegratorOptions& iopt,
                                               const ComparisonOptions& opt, const ComparisonProgress& on_row = {});

/// What a checkpoint of the comparison must match to be resumed: model, integrator, every option
/// but the thread count, and a terrain that is not flat.
nlohmann::json comparison_parameters(const WalkerModel& model, const IntegratorOptions& iopt,
                                     const ComparisonOptions& opt, const WalkTerrain& terrain = {});

}  // namespace saunter::analysis
