#pragma once
/// Fixed-capacity state vectors: dynamic size (the section dimension differs between models) but
/// stored inline, so the hot path never touches the heap.
#include <Eigen/Core>

namespace saunter {

inline constexpr int kMaxStateDim = 8;

/// A full or section state of any model (size = the model's state_dim() or section_dim()).
using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStateDim, 1>;

/// A Jacobian or other small matrix (at most kMaxStateDim square), stored inline.
using StateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStateDim, kMaxStateDim>;

/// A point in the slope frame: x along the slope (downhill positive), y along the slope normal.
struct SlopePoint {
  double x = 0.0;
  double y = 0.0;
};

}  // namespace saunter
