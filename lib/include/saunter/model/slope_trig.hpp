#pragma once
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter {

/// A slope angle [rad] with its sine and cosine, computed once per step instead of per evaluation.
struct SlopeTrig {
  double phi = 0.0, s = 0.0, c = 1.0;
  explicit SlopeTrig(double slope = 0.0) : phi(slope), s(std::sin(slope)), c(std::cos(slope)) {}
};

/// Throws OptionError(field, v, "must be finite with |slope| < pi/2 rad") otherwise.
inline void require_valid_slope(const std::string& field, double slope) {
  if (std::isfinite(slope) && std::abs(slope) < std::numbers::pi / 2) return;
  throw OptionError(field, format_exact(slope), "must be finite with |slope| < pi/2 rad");
}

}  // namespace saunter
