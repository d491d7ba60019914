#pragma once
// Parameter checks shared by the models' validate(): each names the field and the allowed range.
#include <cmath>
#include <stdexcept>
#include <string>

#include "saunter/util/format.hpp"

namespace saunter::detail {

inline void require(bool ok, const std::string& field, double v, const std::string& allowed) {
  if (!ok) throw std::invalid_argument("parameter " + field + " = " + format_exact(v) + ": must be " + allowed);
}
inline void require_positive(const std::string& field, double v) {
  require(std::isfinite(v) && v > 0.0, field, v, "finite and > 0");
}
inline void require_nonnegative(const std::string& field, double v) {
  require(std::isfinite(v) && v >= 0.0, field, v, "finite and >= 0");
}

}  // namespace saunter::detail
