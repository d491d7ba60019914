#pragma once
/// SimdTarget: the instruction set the ensemble's kernels (EnsembleStepMap: its DOP853, the model's
/// vector field and xsimd's sincos on SIMD lanes) run on. Every build carries a kernel for each x86-64
/// target, each compiled in its own translation unit for its own extensions, and picks at run time
/// the widest one the processor runs; the rest of the program is compiled for SAUNTER_ARCH alone.
/// SAUNTER_SIMD=avx512|avx2|sse2|scalar forces one (for tests and comparisons).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace saunter {

enum class SimdTarget {
  scalar,  ///< no SIMD kernel: every walker on the scalar step map (lanes 1)
  sse2,    ///< 2 doubles per register, no FMA (baseline x86-64)
  avx2,    ///< 4 doubles per register, AVX2 with FMA
  avx512,  ///< 8 doubles per register, AVX-512 F/CD/DQ/BW/VL with FMA
};

/// "scalar", "sse2", "avx2", "avx512".
std::string_view to_string(SimdTarget t);
/// Doubles per register of the target's kernel (0 for scalar).
int simd_width(SimdTarget t);
/// The targets this build has a kernel for, best first, and scalar last.
std::vector<SimdTarget> built_simd_targets();
/// The targets of built_simd_targets() that this processor (and its operating system) runs.
std::vector<SimdTarget> available_simd_targets();
/// The instruction-set extensions this processor reports, for messages ("sse2 avx avx2 fma ...").
std::string cpu_extensions();

/// Parses a target's name; throws OptionError("SAUNTER_SIMD", text, ...) naming the allowed
/// values for an unknown one, and naming what this processor has for one it cannot run.
SimdTarget parse_simd_target(const std::string& text);

/// The target the ensemble runs on: the one set by set_simd_target, else SAUNTER_SIMD if set (read
/// and checked once, on the first call: it throws as parse_simd_target does), else the best available.
SimdTarget active_simd_target();
/// Forces the target for the rest of the process (tests, and front ends with a flag of their own),
/// or with nullopt returns to the default; throws as parse_simd_target does for a target this
/// processor cannot run. Engines made before keep theirs.
void set_simd_target(std::optional<SimdTarget> t);
/// "avx512 (this CPU runs avx512, avx2, sse2, scalar)": for --version and the logs.
std::string describe_simd();

}  // namespace saunter
