#pragma once
/// The reference swing-phase integrator: CVODES (variable-order Adams, fixed-point iteration, which
/// suits this non-stiff problem) with its own root finding for the events.
#include <memory>

#include "saunter/model/walker_model.hpp"
#include "saunter/sim/swing_integrator.hpp"

namespace saunter {

/// A CVODES-based integrator for any model (with `sensitivities`, CVODES forward sensitivities).
/// The SUNDIALS objects are owned per instance.
std::unique_ptr<SwingIntegrator> make_sundials_swing_integrator(ModelPtr model, const IntegratorOptions& opt,
                                                                bool sensitivities = false);

}  // namespace saunter
