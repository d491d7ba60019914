#pragma once
/// The ensemble's kernel factories, one per SIMD target, each defined in its own translation unit
/// (ensemble_engine_target.cpp compiled once per target with that target's extensions,
/// lib/CMakeLists.txt). Only ensemble_step_map.cpp calls them, after checking that the processor
/// runs the target (SimdTarget), so no other code ever executes their instructions.
#include <memory>

#include "saunter/sim/ensemble_step_map.hpp"

namespace saunter {
class ArcFootBiped;
struct IntegratorOptions;
}  // namespace saunter

namespace saunter {

/// What a kernel does for EnsembleStepMap, whatever its target.
class EnsembleStepMap::Engine {
 public:
  virtual ~Engine() = default;
  virtual int lanes() const = 0;
  virtual void run(const NextJob& next, const OnStep& on_step, bool from_post_impact) = 0;
  virtual void set_next_slope(int lane, double slope) = 0;
};

}  // namespace saunter

namespace saunter::sim::detail {

/// The engine for `groups` registers (1, 2 or 4) of the target's width per lane group; `controlled`
/// as EnsembleStepMap's.
using EngineFactory = std::unique_ptr<EnsembleStepMap::Engine> (*)(const ArcFootBiped& m, const IntegratorOptions& opt,
                                                                   int groups, bool controlled);

std::unique_ptr<EnsembleStepMap::Engine> make_ensemble_engine_sse2(const ArcFootBiped&, const IntegratorOptions&, int, bool);
std::unique_ptr<EnsembleStepMap::Engine> make_ensemble_engine_avx2(const ArcFootBiped&, const IntegratorOptions&, int, bool);
std::unique_ptr<EnsembleStepMap::Engine> make_ensemble_engine_avx512(const ArcFootBiped&, const IntegratorOptions&, int, bool);

}  // namespace saunter::sim::detail
