#pragma once
/// The k-step map P^k with its exact Jacobians (chain rule over the step Jacobians).
#include <atomic>
#include <vector>

#include "saunter/sim/step_map.hpp"

namespace saunter::analysis {

struct PeriodicMapResult {
  FallReason reason = FallReason::none;  ///< none if all k steps walked
  bool walked() const { return reason == FallReason::none; }
  int fell_at = 0;                       ///< 1-based step that fell
  StateVector end;                       ///< P^k(s)
  std::vector<StateVector> points;       ///< s_0 = s, ..., s_{k-1}
  std::vector<double> step_periods;      ///< one per step
  double gait_period = 0.0;              ///< sum of the step periods
  StateMatrix dF_ds;                     ///< d P^k / ds
  StateVector dF_dslope;                 ///< d P^k / dslope
  StateVector dT_ds;                     ///< gradient of the gait period
  double dT_dslope = 0.0;
  bool stopped = false;                  ///< `stop` was set before the k steps were done (the rest is partial)
};

/// k >= 1 steps from s at `slope` with Jacobians. `stop` (null: never) is checked before each step.
PeriodicMapResult periodic_map(StepMap& map, const StateVector& s, double slope, Controller& ctl, int k,
                               const std::atomic<bool>* stop = nullptr);

}  // namespace saunter::analysis
