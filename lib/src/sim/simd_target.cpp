#include "saunter/sim/simd_target.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>

#include "saunter/util/choice_list.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter {
namespace {

constexpr SimdTarget kAll[] = {SimdTarget::avx512, SimdTarget::avx2, SimdTarget::sse2, SimdTarget::scalar};

// The kernels lib/CMakeLists.txt built (SAUNTER_SIMD_TARGETS; none off x86-64: the scalar path only).
constexpr bool built(SimdTarget t) {
  switch (t) {
    case SimdTarget::scalar: return true;
#if defined(SAUNTER_SIMD_KERNEL_sse2)
    case SimdTarget::sse2: return true;
#endif
#if defined(SAUNTER_SIMD_KERNEL_avx2)
    case SimdTarget::avx2: return true;
#endif
#if defined(SAUNTER_SIMD_KERNEL_avx512)
    case SimdTarget::avx512: return true;
#endif
    default: return false;
  }
}

// __builtin_cpu_supports also asks the operating system (XGETBV) whether it saves the wider
// registers, which cpuid's feature bits alone do not say.
// SAUNTER_CPU_CHECK_PRETEND_MISSING=NAME acts as if the processor lacked NAME (a test hook, as
// cli/cpu_check.cpp's).
bool pretend_missing(const char* name) {
  const char* p = std::getenv("SAUNTER_CPU_CHECK_PRETEND_MISSING");
  return p && std::strcmp(p, name) == 0;
}

bool cpu_runs(SimdTarget t) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  const auto has = [](const char* name, bool supported) { return supported && !pretend_missing(name); };
  switch (t) {
    case SimdTarget::scalar: return true;
    case SimdTarget::sse2: return has("sse2", __builtin_cpu_supports("sse2"));
    case SimdTarget::avx2: return has("avx2", __builtin_cpu_supports("avx2")) && has("fma", __builtin_cpu_supports("fma"));
    case SimdTarget::avx512:
      return has("avx512f", __builtin_cpu_supports("avx512f")) && __builtin_cpu_supports("avx512cd") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
             has("avx2", __builtin_cpu_supports("avx2")) && has("fma", __builtin_cpu_supports("fma"));
  }
  return false;
#else
  return t == SimdTarget::scalar;
#endif
}

std::string list_names(const std::vector<SimdTarget>& v) {
  std::vector<std::string> names;
  for (SimdTarget t : v) names.emplace_back(to_string(t));
  return or_list(names);
}

constexpr int kUnset = -1;
std::atomic<int> g_forced{kUnset};  // set_simd_target's choice
std::once_flag g_env_once;
std::optional<SimdTarget> g_env;      // SAUNTER_SIMD's, when set and valid
std::optional<OptionError> g_env_error;

}  // namespace

std::string_view to_string(SimdTarget t) {
  switch (t) {
    case SimdTarget::scalar: return "scalar";
    case SimdTarget::sse2: return "sse2";
    case SimdTarget::avx2: return "avx2";
    case SimdTarget::avx512: return "avx512";
  }
  return "?";
}

int simd_width(SimdTarget t) {
  switch (t) {
    case SimdTarget::scalar: return 0;
    case SimdTarget::sse2: return 2;
    case SimdTarget::avx2: return 4;
    case SimdTarget::avx512: return 8;
  }
  return 0;
}

std::vector<SimdTarget> built_simd_targets() {
  std::vector<SimdTarget> v;
  for (SimdTarget t : kAll)
    if (built(t)) v.push_back(t);
  return v;
}

std::vector<SimdTarget> available_simd_targets() {
  std::vector<SimdTarget> v;
  for (SimdTarget t : built_simd_targets())
    if (cpu_runs(t)) v.push_back(t);
  return v;
}

std::string cpu_extensions() {
  std::string s;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  // The ones the targets need, in the order of the targets.
#define SAUNTER_EXT(name) \
  if (__builtin_cpu_supports(name) && !pretend_missing(name)) s += std::string(s.empty() ? "" : " ") + name;
  SAUNTER_EXT("sse2") SAUNTER_EXT("avx") SAUNTER_EXT("avx2") SAUNTER_EXT("fma") SAUNTER_EXT("avx512f")
  SAUNTER_EXT("avx512cd") SAUNTER_EXT("avx512dq") SAUNTER_EXT("avx512bw") SAUNTER_EXT("avx512vl")
#undef SAUNTER_EXT
#endif
  return s.empty() ? "none of sse2, avx2, fma, avx512f" : s;
}

SimdTarget parse_simd_target(const std::string& text) {
  const std::vector<SimdTarget> built = built_simd_targets();
  const auto it = std::find_if(built.begin(), built.end(), [&](SimdTarget t) { return to_string(t) == text; });
  if (it == built.end()) throw OptionError("SAUNTER_SIMD", text, "must be " + list_names(built));
  if (!cpu_runs(*it))
    throw OptionError("SAUNTER_SIMD", text,
                      "this processor cannot run it (it has " + cpu_extensions() + "); allowed here: " +
                          list_names(available_simd_targets()));
  return *it;
}

SimdTarget active_simd_target() {
  if (const int f = g_forced.load(std::memory_order_acquire); f != kUnset) return static_cast<SimdTarget>(f);
  std::call_once(g_env_once, [] {
    const char* e = std::getenv("SAUNTER_SIMD");
    if (!e || !*e) return;
    try {
      g_env = parse_simd_target(e);
    } catch (const OptionError& err) {
      g_env_error = err;
    }
  });
  if (g_env_error) throw *g_env_error;
  return g_env ? *g_env : available_simd_targets().front();
}

void set_simd_target(std::optional<SimdTarget> t) {
  if (t && !cpu_runs(*t)) parse_simd_target(std::string(to_string(*t)));  // throws, naming what the CPU has
  g_forced.store(t ? static_cast<int>(*t) : kUnset, std::memory_order_release);
}

std::string describe_simd() {
  std::string s = std::string(to_string(active_simd_target())) + " (this CPU runs ";
  const std::vector<SimdTarget> v = available_simd_targets();
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::string(to_string(v[i]));
  return s + ")";
}

}  // namespace saunter
