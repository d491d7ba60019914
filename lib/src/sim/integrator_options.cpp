#include "saunter/sim/integrator_options.hpp"

#include <cmath>
#include <stdexcept>

namespace saunter {

IntegratorKind parse_integrator_kind(const std::string& s) {
  if (s == "fast") return IntegratorKind::fast;
  if (s == "sundials") return IntegratorKind::sundials;
  throw std::invalid_argument("integrator '" + s + "': allowed values are fast, sundials");
}

std::string to_string(IntegratorKind k) { return k == IntegratorKind::fast ? "fast" : "sundials"; }

void IntegratorOptions::validate() const {
  auto num = [](double v) { return std::to_string(v); };
  if (!(std::isfinite(rtol) && rtol >= 1e-14 && rtol <= 1e-2))
    throw std::invalid_argument("rtol = " + num(rtol) + ": must be in [1e-14, 1e-2]");
  if (!(std::isfinite(atol) && atol > 0.0))
    throw std::invalid_argument("atol = " + num(atol) + ": must be finite and > 0");
  if (t_max && !(std::isfinite(*t_max) && *t_max > 0.0))
    throw std::invalid_argument("t_max = " + num(*t_max) + ": must be finite and > 0");
  if (min_hip_height && !std::isfinite(*min_hip_height))
    throw std::invalid_argument("min_hip_height must be finite");
  if (max_steps < 1) throw std::invalid_argument("max_steps = " + std::to_string(max_steps) + ": must be >= 1");
}

}  // namespace saunter
