#pragma once
/// Finite-difference derivatives of the step map: the independent check of the sensitivity-based
/// Jacobians (central differences, optionally Richardson-extrapolated).
#include <optional>

#include "saunter/sim/step_map.hpp"

namespace saunter::analysis {

struct FiniteDifferenceOptions {
  double step = 1e-4;       ///< absolute perturbation h (in section units, torque, slope), > 0
  bool richardson = true;   ///< combine h and h/2: (4 D(h/2) - D(h)) / 3, error O(h^4)
  void validate() const;
};

/// dP/ds, dP/du and dP/dslope by differences; nothing if any perturbed step fell.
std::optional<StepJacobian> finite_difference_jacobian(StepMap& map, const StateVector& s, double slope,
                                                       Controller& ctl, const FiniteDifferenceOptions& opt = {});

}  // namespace saunter::analysis
