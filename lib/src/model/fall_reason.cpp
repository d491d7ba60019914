#include "saunter/model/fall_reason.hpp"

namespace saunter {

std::string_view to_string(FallReason r) {
  switch (r) {
    case FallReason::none: return "";
    case FallReason::hip_too_low: return "hip_too_low";
    case FallReason::walked_backward: return "walked_backward";
    case FallReason::no_heel_strike: return "no_heel_strike";
    case FallReason::non_finite: return "non_finite";
    case FallReason::integrator_failure: return "integrator_failure";
  }
  return "unknown";
}

std::optional<FallReason> parse_fall_reason(std::string_view s) {
  for (FallReason r : kFallReasons)
    if (to_string(r) == s) return r;
  return std::nullopt;
}

}  // namespace saunter
