// The ensemble's kernels for one SIMD target (SAUNTER_SIMD_TARGET: sse2, avx2 or avx512), compiled
// once per target with its extensions (lib/CMakeLists.txt). Everything this file instantiates is a
// template of the target's xsimd architecture, so its code has names of its own and cannot stand in
// for the rest of the program's (scripts/check_simd_dispatch.py checks the binary for that).
#include <stdexcept>
#include <string>

#include <xsimd/xsimd.hpp>

#include "saunter/model/arc_foot_biped.hpp"
#include "detail/ensemble_engines.hpp"
#include "detail/ensemble_swing_integrator.hpp"

namespace saunter::sim::detail {
namespace {

#if defined(SAUNTER_SIMD_TARGET_sse2)
using Arch = xsimd::sse2;
#elif defined(SAUNTER_SIMD_TARGET_avx2)
using Arch = xsimd::fma3<xsimd::avx2>;
#elif defined(SAUNTER_SIMD_TARGET_avx512)
using Arch = xsimd::avx512bw;
#else
#error "SAUNTER_SIMD_TARGET_<name> must be defined by the build (lib/CMakeLists.txt)"
#endif

template <int B>
std::unique_ptr<EnsembleStepMap::Engine> make_b(const ArcFootBiped& m, const IntegratorOptions& opt, bool controlled) {
  // Passive walkers skip the two quadrature rows: a third less arithmetic in every stage.
  if (controlled) return std::make_unique<EnsembleSwingIntegrator<ArcFootBiped, B, Arch, true>>(m, opt);
  return std::make_unique<EnsembleSwingIntegrator<ArcFootBiped, B, Arch, false>>(m, opt);
}

}  // namespace

#define SAUNTER_CAT2(a, b) a##b
#define SAUNTER_CAT(a, b) SAUNTER_CAT2(a, b)
std::unique_ptr<EnsembleStepMap::Engine> SAUNTER_CAT(make_ensemble_engine_, SAUNTER_SIMD_TARGET)(
    const ArcFootBiped& m, const IntegratorOptions& opt, int groups, bool controlled) {
  switch (groups) {
    case 1: return make_b<1>(m, opt, controlled);
    case 2: return make_b<2>(m, opt, controlled);
    case 4: return make_b<4>(m, opt, controlled);
    default: throw std::invalid_argument("EnsembleStepMap: register groups must be 1, 2 or 4 (got " + std::to_string(groups) + ")");
  }
}

}  // namespace saunter::sim::detail
