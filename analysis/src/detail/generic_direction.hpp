#pragma once
#include <cmath>

#include <Eigen/Core>

namespace saunter::analysis::detail {

// The fixed generic unit direction (1, 1/sqrt 2, 1/sqrt 3, ...): no random draw, so runs repeat.
inline Eigen::VectorXd generic_direction(Eigen::Index d) {
  Eigen::VectorXd v(d);
  for (Eigen::Index i = 0; i < d; ++i) v[i] = 1.0 / std::sqrt(static_cast<double>(i + 1));
  return v.normalized();
}

}  // namespace saunter::analysis::detail
