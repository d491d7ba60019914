#include "saunter/sim/integrator_options.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"

#include <cmath>
#include <stdexcept>

namespace saunter {

IntegratorKind parse_integrator_kind(const std::string& s) {
  if (s == "fast") return IntegratorKind::fast;
  if (s == "sundials") return IntegratorKind::sundials;
  throw OptionError("integrator", s, "allowed values are fast, sundials");
}

std::string to_string(IntegratorKind k) { return k == IntegratorKind::fast ? "fast" : "sundials"; }

void IntegratorOptions::validate() const {
  require_option(std::isfinite(rtol) && rtol >= 1e-14 && rtol <= 1e-2, "rtol", format_g(rtol), "must be in [1e-14, 1e-2]");
  require_option(std::isfinite(atol) && atol > 0.0, "atol", format_g(atol), "must be finite and > 0");
  if (t_max)
    require_option(std::isfinite(*t_max) && *t_max > 0.0 && *t_max <= 1000.0, "t_max", format_g(*t_max),
                   "must be in (0, 1000] (the longest step [s; scaled time for the simplest walker])");
  if (min_hip_height)
    require_option(std::isfinite(*min_hip_height), "min_hip_height", format_g(*min_hip_height), "must be finite");
  require_option(max_steps >= 1, "max_steps", std::to_string(max_steps), "must be >= 1");
}

}  // namespace saunter
