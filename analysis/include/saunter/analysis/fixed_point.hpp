#pragma once
/// Period-k fixed points of the step map by a damped Newton method on P^k(s) - s, for any model.
#include <atomic>
#include <string>
#include <vector>

#include "saunter/analysis/floquet.hpp"
#include "saunter/analysis/periodic_map.hpp"

namespace saunter::analysis {

struct NewtonOptions {
  int period = 1;            ///< k >= 1
  double tolerance = 1e-11;  ///< on the max-norm of P^k(s) - s
  int max_iterations = 40;
  double min_damping = 1.0 / 1024;  ///< smallest line-search factor before giving up
  /// Checked before each step (null: never): once set, the iteration ends, not_converged with the
  /// message "stopped".
  const std::atomic<bool>* stop = nullptr;
  void validate() const;
};

enum class FixedPointStatus {
  converged,
  not_converged,  ///< iteration limit or line search exhausted
  fell,           ///< the walker fell from every trial point near the last iterate
  singular,       ///< D P^k - I singular (a fold or a degenerate guess)
};
std::string to_string(FixedPointStatus s);

struct FixedPoint {
  FixedPointStatus status = FixedPointStatus::not_converged;
  bool converged() const { return status == FixedPointStatus::converged; }
  int period = 1;
  StateVector state;               ///< the fixed point (first point of the orbit)
  std::vector<StateVector> orbit;  ///< the k section states
  std::vector<double> step_periods;
  double gait_period = 0.0;        ///< sum of the k step periods
  double residual = 0.0;           ///< max-norm of P^k(s) - s at `state`
  int iterations = 0;
  StateMatrix jacobian;            ///< D P^k at `state` (the monodromy matrix)
  StateVector dslope;              ///< d P^k / dslope at `state`
  FloquetAnalysis floquet;
  std::string message;             ///< why it did not converge
};

/// Newton from `guess` at `slope`. Physics failures are statuses, never exceptions.
FixedPoint find_fixed_point(StepMap& map, const StateVector& guess, double slope, Controller& ctl,
                            const NewtonOptions& opt = {});

}  // namespace saunter::analysis
