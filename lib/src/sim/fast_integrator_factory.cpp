// The fast path of each built-in model: FastSwingIntegrator instantiated for its concrete type, so
// its vector field is inlined. One line per model; the model layer knows nothing of integrators.
#include <stdexcept>

#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "saunter/model/simplest_walker.hpp"
#include "saunter/sim/detail/fast_swing_integrator.hpp"
#include "saunter/sim/sundials_swing_integrator.hpp"
#include "saunter/sim/swing_integrator.hpp"

namespace saunter {
namespace {

std::unique_ptr<SwingIntegrator> make_fast_integrator_for(const WalkerModel& model, const IntegratorOptions& opt,
                                                          bool sensitivities) {
  if (const auto* m = dynamic_cast<const ArcFootBiped*>(&model)) return sim::detail::make_fast_swing_integrator(*m, opt, sensitivities);
  if (const auto* m = dynamic_cast<const SimplestWalker*>(&model)) return sim::detail::make_fast_swing_integrator(*m, opt, sensitivities);
  if (const auto* m = dynamic_cast<const RimlessWheel*>(&model)) return sim::detail::make_fast_swing_integrator(*m, opt, sensitivities);
  throw std::invalid_argument("model " + model.name() +
                              ": has no fast integrator (a model defined outside saunter); use the sundials integrator");
}

}  // namespace

std::unique_ptr<SwingIntegrator> make_swing_integrator(const ModelPtr& model, const IntegratorOptions& opt,
                                                       bool sensitivities) {
  if (opt.kind == IntegratorKind::sundials) return make_sundials_swing_integrator(model, opt, sensitivities);
  return make_fast_integrator_for(*model, opt, sensitivities);
}

}  // namespace saunter
