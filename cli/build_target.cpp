// The instruction-set extensions this build's code may use, read from the compiler's predefined
// macros in a file compiled with the project's -march (SAUNTER_ARCH) like every other: data only,
// so that cpu_check.cpp, compiled for baseline x86-64, can read it before any of that code runs.
#include "build_target.hpp"

namespace saunter::cli {

const BuildTarget& build_target() {
  static constexpr BuildTarget t{
#if defined(__SSE4_2__)
      true,
#else
      false,
#endif
#if defined(__AVX2__)
      true,
#else
      false,
#endif
#if defined(__FMA__)
      true,
#else
      false,
#endif
#if defined(__BMI2__)
      true,
#else
      false,
#endif
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
      true,
#else
      false,
#endif
  };
  return t;
}

}  // namespace saunter::cli
