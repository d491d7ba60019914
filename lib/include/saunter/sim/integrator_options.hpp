#pragma once
#include <optional>
#include <string>

namespace saunter {

/// Which swing-phase integrator to use.
enum class IntegratorKind {
  fast,      ///< fixed-size DOP853 with dense output (sweeps, learning); default
  sundials,  ///< CVODES (Adams) with its root finding: the reference path
};

/// "fast" or "sundials"; throws std::invalid_argument naming the allowed values otherwise.
IntegratorKind parse_integrator_kind(const std::string& s);
std::string to_string(IntegratorKind k);

/// Options of one swing-phase integration. Defaults are the toolkit's reference accuracy.
struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::fast;
  double rtol = 1e-10;  ///< relative tolerance, in (0, 1e-2]
  double atol = 1e-12;  ///< absolute tolerance, > 0
  /// Longest step duration before "no heel strike" (default: the model's).
  std::optional<double> t_max;
  /// Hip-height threshold of the fall condition (default: the model's).
  std::optional<double> min_hip_height;
  long max_steps = 1000000;  ///< integrator steps per walking step
  /// Throws std::invalid_argument naming the bad field and its allowed range.
  void validate() const;
};

}  // namespace saunter
