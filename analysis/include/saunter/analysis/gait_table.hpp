#pragma once
/// The passive period-1 gait on a grid of slopes: one seeded search at a start slope, then Newton
/// continued along the grid in both directions. Cheap enough to call before every training run or
/// evaluation: the search takes about 0.35 s (arc-foot), the continuation about 40 ms for 15 to 57 slopes.
#include <cstdint>
#include <optional>
#include <vector>

#include "saunter/analysis/fixed_point.hpp"

namespace saunter::analysis {

struct GaitTableOptions {
  /// Where the seeded search (passive_gait) looks first; default: the grid slope nearest the
  /// middle of the grid. If it finds nothing there, the other grid slopes are searched in order of
  /// distance from it until one has a gait.
  std::optional<double> start_slope;
  /// A guess of the gait at start_slope (required with it): Newton from it replaces the search
  /// (about 0.35 s of the table's cost) when it converges.
  std::optional<StateVector> start_guess;
  std::uint64_t seed = 1;  ///< of the search
  NewtonOptions newton;    ///< of the continuation (period forced to 1)
  void validate() const;
};

struct GaitTableEntry {
  double slope = 0.0;        ///< the grid slope [rad]
  bool found = false;        ///< a period-1 gait was found at this slope
  double source_slope = 0.0; ///< the slope the gait belongs to (== slope if found; else the nearest found)
  StateVector gait;          ///< section state of the gait at source_slope (empty if none anywhere)
  double spectral_radius = NAN;  ///< of that gait
};

/// One entry per slope of `slopes` (in that order; any order is accepted). Slopes without a
/// passive period-1 gait on the continued branch get the gait of the nearest slope that has one
/// (`found` false). If no slope has one, every entry has an empty gait. Throws
/// std::invalid_argument on an empty grid, a non-finite slope or bad options.
std::vector<GaitTableEntry> passive_gait_table(const ModelPtr& model, const std::vector<double>& slopes,
                                               const IntegratorOptions& iopt, const GaitTableOptions& opt = {});

/// `n` slopes evenly spaced over [lo, hi], both ends included (n = 1: lo).
std::vector<double> slope_grid(double lo, double hi, int n);

}  // namespace saunter::analysis
