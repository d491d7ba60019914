#pragma once
/// What a walk did: how far it went, why it stopped, whether and when it settled on a period-1 gait.
#include <optional>

#include "saunter/sim/walk.hpp"

namespace saunter::analysis {

struct WalkSummaryOptions {
  /// Convergence: max-norm of s_{k+1} - s_k below this for the rest of the walk.
  double convergence_tol = 1e-8;
  void validate() const;
};

struct WalkSummary {
  long steps_attempted = 0;
  long steps_walked = 0;
  bool fell = false;
  long fall_step = 0;  ///< 1-based step that fell (if fell)
  FallReason fall_reason = FallReason::none;
  /// First k such that |s_{j+1} - s_j| < tol for all j >= k (steps counted from the start), if any.
  std::optional<long> converged_at;
  double final_step_change = 0.0;  ///< |s_N - s_{N-1}| over the last two walked steps
  double mean_step_period = 0.0;   ///< over walked steps [s]
  double mean_step_length = 0.0;   ///< [m]
  double total_energy_loss = 0.0;  ///< [J]
  double total_work = 0.0;         ///< actuator work [J]
  double distance = 0.0;           ///< along the slope [m]
  double duration = 0.0;           ///< [s]
};

/// Summarises `walk`, started from section state s0.
WalkSummary summarize_walk(const WalkResult& walk, const StateVector& s0, const WalkSummaryOptions& opt = {});

}  // namespace saunter::analysis
