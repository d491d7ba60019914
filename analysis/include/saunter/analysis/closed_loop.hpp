#pragma once
/// The controller grammar (every --controller form, docs/control.md) and the closed loops that
/// need analysis to be built: energy shaping about a reference gait found by the fixed-point
/// search, and energy shaping at its best (gain tuned per slope by NLopt). The core has the
/// controllers themselves (saunter/control/), and no grammar.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/energy_shaping_controller.hpp"

namespace saunter::analysis {

/// The most stable passive period-1 gait at `slope` (seeded search), if any.
std::optional<FixedPoint> passive_gait(const ModelPtr& model, double slope, const IntegratorOptions& iopt,
                                       std::uint64_t seed = 1);

struct EnergyTuningOptions {
  double k_max = 50.0;   ///< gains searched in [0, k_max]
  double u_max = 10.0;   ///< torque bound of the tuned controller
  std::optional<double> reference_slope;  ///< default: the slope itself
  /// The passive period-1 gait at the reference slope, if known (skips its search).
  std::optional<StateVector> reference_gait;
  int max_evaluations = 40;
  void validate() const;
};

struct EnergyTuning {
  bool found = false;            ///< false: no reference gait, or no gain gives a closed-loop gait
  EnergyShapingParameters parameters;
  FixedPoint gait;               ///< the closed-loop gait with the tuned gain
  std::string message;
};

/// The gain minimising the spectral radius of the closed-loop period-1 gait at `slope`.
EnergyTuning tune_energy_shaping(const ModelPtr& model, double slope, const IntegratorOptions& iopt,
                                 const EnergyTuningOptions& opt = {});

/// The accepted --controller forms, for help texts and messages.
const char* controller_forms();

/// A controller from its command-line spelling, every --controller form (docs/control.md): passive,
/// torque:U, energy:k=K,eref=E[,umax=U], linear:FILE, policy:FILE, energy:k=K (E_ref of the
/// passive gait of the current slope, from an energy schedule), energy:k=K,ref=SLOPE (E_ref of the passive gait at
/// SLOPE) and energy-best (the gain tuned at `slope`; for jobs spanning slopes, which pass no
/// slope, the gain tuned per slope and scheduled). Throws OptionError on "controller" (a
/// std::invalid_argument) naming the spec and why: a bad form, a bad file, or a model without a
/// hip actuator given a controller that is not passive.
std::unique_ptr<Controller> make_closed_loop(const std::string& spec, const ModelPtr& model,
                                             const IntegratorOptions& iopt, std::optional<double> slope);

/// Refuses `spec` as make_closed_loop would (the same parser, OptionError on "controller"), without
/// its seconds of work: no gait search, no gain tuning. For jobs that take several controllers, so
/// that a bad last one is refused before the first is built.
void check_closed_loop(const std::string& spec, const ModelPtr& model, std::optional<double> slope);

}  // namespace saunter::analysis
