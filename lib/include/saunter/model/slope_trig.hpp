#pragma once
#include <cmath>

namespace saunter {

/// A slope angle [rad] with its sine and cosine, computed once per step instead of per evaluation.
struct SlopeTrig {
  double phi = 0.0, s = 0.0, c = 1.0;
  explicit SlopeTrig(double slope = 0.0) : phi(slope), s(std::sin(slope)), c(std::cos(slope)) {}
};

}  // namespace saunter
