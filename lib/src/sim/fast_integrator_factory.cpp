// The fast path of each built-in model: FastSwingIntegrator instantiated for its concrete type, so
// its vector field is inlined. One line per model; the model layer knows nothing of integrators.
#include <stdexcept>

#include <xsimd/xsimd.hpp>

#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "saunter/model/simplest_walker.hpp"
#include "saunter/model/sincos_pair.hpp"
#include "saunter/sim/sundials_swing_integrator.hpp"
#include "saunter/sim/swing_integrator.hpp"
#include "detail/fast_swing_integrator.hpp"  // private: not installed

namespace saunter {

// Defined here, where the fast integrators' vector fields are instantiated, so that they inline
// it: as an out-of-line call it cost 11% of an arc-foot step (docs/performance.md). Callers in
// other translation units get the out-of-line copy of the same code.
SinCosPair sincos_pair(double a, double b) {
#if XSIMD_WITH_SSE2 || XSIMD_WITH_NEON64
  using Pair = xsimd::make_sized_batch_t<double, 2>;  // SSE2..4 on x86-64, NEON on arm64
  alignas(16) const double in[2] = {a, b};
  alignas(16) double s[2], c[2];
  const auto [sv, cv] = xsimd::sincos(Pair::load_aligned(in));
  sv.store_aligned(s);
  cv.store_aligned(c);
  return {s[0], c[0], s[1], c[1]};
#else
  return {std::sin(a), std::cos(a), std::sin(b), std::cos(b)};
#endif
}

namespace {

std::unique_ptr<SwingIntegrator> make_fast_integrator_for(const WalkerModel& model, const IntegratorOptions& opt,
                                                          bool sensitivities, const ParameterDirection* dir) {
  if (const auto* m = dynamic_cast<const ArcFootBiped*>(&model)) return sim::detail::make_fast_swing_integrator(*m, opt, sensitivities, dir);
  if (const auto* m = dynamic_cast<const SimplestWalker*>(&model)) return sim::detail::make_fast_swing_integrator(*m, opt, sensitivities, dir);
  if (const auto* m = dynamic_cast<const RimlessWheel*>(&model)) return sim::detail::make_fast_swing_integrator(*m, opt, sensitivities, dir);
  throw std::invalid_argument("model " + model.name() +
                              ": has no fast integrator (a model defined outside saunter); use the sundials integrator");
}

}  // namespace

std::unique_ptr<SwingIntegrator> make_swing_integrator(const ModelPtr& model, const IntegratorOptions& opt,
                                                       bool sensitivities, const ParameterDirection* direction) {
  if (opt.kind == IntegratorKind::sundials) {
    if (direction)
      throw std::invalid_argument("parameter " + direction->name() +
                                  ": derivatives in a model parameter need the fast integrator (allowed: --integrator fast)");
    return make_sundials_swing_integrator(model, opt, sensitivities);
  }
  return make_fast_integrator_for(*model, opt, sensitivities, direction);
}

}  // namespace saunter
