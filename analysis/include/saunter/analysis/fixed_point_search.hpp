#pragma once
/// Fixed points without a guess: multi-start bounded minimisation of |P^k(s) - s|^2 (NLopt BOBYQA,
/// falls penalised) from seeded random starts in a box of section states, each polished by Newton.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "saunter/analysis/fixed_point.hpp"

namespace saunter::analysis {

struct SearchOptions {
  int period = 1;                   ///< k >= 1
  int starts = 200;                 ///< random starts, >= 1 (most fall at once and cost one step)
  std::uint64_t seed = 1;           ///< of the start sampler (recorded in outputs)
  int max_evaluations = 300;        ///< per local minimisation
  std::optional<SectionBox> box;    ///< default: the model's plausible_section_box()
  double distinct_tolerance = 1e-7; ///< fixed points closer than this (max-norm) are one
  NewtonOptions newton;             ///< polishing (its period is overridden by `period`)
  /// Called after each start (for progress); may be empty.
  std::function<void()> on_start_done;
  /// Checked before each start: once true, the search returns what it has found so far.
  const std::atomic<bool>* stop = nullptr;
  void validate(int section_dim) const;
};

/// All distinct converged period-k fixed points found, each orbit reported once (by its first point
/// in the search order), most stable first. Orbits whose minimal period is below k are dropped.
std::vector<FixedPoint> search_fixed_points(StepMap& map, double slope, Controller& ctl, const SearchOptions& opt);

/// The smallest p dividing k with P^p(s) = s along the orbit to `tol` (for an orbit from find_fixed_point).
int minimal_period(const FixedPoint& fp, double tol);

}  // namespace saunter::analysis
