#pragma once
#include <array>
#include <optional>
#include <string_view>

namespace saunter {

/// Why a step did not end in a heel strike. `none` means the walker walked.
enum class FallReason {
  none,
  hip_too_low,     ///< the hip dropped below the height threshold
  walked_backward, ///< the stance leg stopped and turned back uphill before passing upright
  no_heel_strike,  ///< no admissible heel strike before t_max
  non_finite,      ///< a state component became NaN or infinite
  integrator_failure, ///< the integrator gave up (step size underflow, too many steps)
};

/// Every reason, `none` first: the one list that parsers and tables iterate over.
inline constexpr std::array<FallReason, 6> kFallReasons{FallReason::none,           FallReason::hip_too_low,
                                                        FallReason::walked_backward, FallReason::no_heel_strike,
                                                        FallReason::non_finite,      FallReason::integrator_failure};

/// The CSV/JSON spelling of a fall reason ("" for none).
std::string_view to_string(FallReason r);
/// The reason spelled `s` by to_string(), or nothing.
std::optional<FallReason> parse_fall_reason(std::string_view s);

}  // namespace saunter
