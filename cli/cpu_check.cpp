// Before anything else of the program runs: does this CPU have the instruction-set extensions the
// build was compiled for (SAUNTER_ARCH, x86-64-v3 by default: AVX2, FMA, BMI2)? Without them the
// first such instruction would end the program with SIGILL and no word of why; this says which
// extension is missing and how to build for the machine, and exits 2. Compiled for baseline
// x86-64 (cli/CMakeLists.txt) and run as a constructor of the highest priority, ahead of every
// static initialiser of the program (those of the shared libraries, compiled for baseline too, run
// earlier). SAUNTER_CPU_CHECK_PRETEND_MISSING=NAME makes it act as if NAME were missing (a test hook).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "build_target.hpp"

namespace {

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
bool has(const char* name, bool supported) {
  const char* pretend = std::getenv("SAUNTER_CPU_CHECK_PRETEND_MISSING");
  return supported && !(pretend && std::strcmp(pretend, name) == 0);
}

__attribute__((constructor(101))) void check_cpu() {
  __builtin_cpu_init();
  const saunter::cli::BuildTarget& t = saunter::cli::build_target();
  const char* missing = nullptr;
  if (t.sse4_2 && !has("sse4.2", __builtin_cpu_supports("sse4.2"))) missing = "sse4.2";
  else if (t.avx2 && !has("avx2", __builtin_cpu_supports("avx2"))) missing = "avx2";
  else if (t.fma && !has("fma", __builtin_cpu_supports("fma"))) missing = "fma";
  else if (t.bmi2 && !has("bmi2", __builtin_cpu_supports("bmi2"))) missing = "bmi2";
  else if (t.avx512 && !(has("avx512f", __builtin_cpu_supports("avx512f")) && __builtin_cpu_supports("avx512bw") &&
                         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl")))
    missing = "avx512f/bw/dq/vl";
  if (!missing) return;
  std::fprintf(stderr,
               "saunter: error: this CPU lacks %s, which this build of saunter was compiled to use (SAUNTER_ARCH = %s); "
               "build it on or for this machine: cmake -DSAUNTER_ARCH=x86-64 (or native) ...\n",
               missing, SAUNTER_ARCH_NAME);
  std::_Exit(2);
}
#endif

}  // namespace
