#pragma once
// What the saunter executable was compiled to run on (docs/performance.md, "The build's target").

namespace saunter::cli {

/// The x86-64 extensions the build's code may use (from the compiler's macros under SAUNTER_ARCH).
struct BuildTarget {
  bool sse4_2 = false, avx2 = false, fma = false, bmi2 = false;
  bool avx512 = false;  ///< F, BW, DQ and VL together (x86-64-v4)
};
const BuildTarget& build_target();

}  // namespace saunter::cli
