#pragma once
/// Shared event bookkeeping of both integrators: the three swing-phase events and their directions.
#include <array>

#include "saunter/model/fall_reason.hpp"

namespace saunter::sim::detail {

/// Event 0: heel strike (guard decreasing through 0); 1: stance leg turns back (rate increasing
/// through 0); 2: hip height minus threshold decreasing through 0.
inline constexpr int kEventCount = 3;
inline constexpr std::array<int, kEventCount> kEventDirection{-1, +1, -1};
inline constexpr std::array<FallReason, kEventCount> kEventReason{
    FallReason::none, FallReason::walked_backward, FallReason::hip_too_low};

/// Whether event i crossed zero between two consecutive values in its direction. A value exactly
/// zero at the start does not count (the step starts on the heel-strike guard).
inline bool crossed(int i, double before, double after) {
  return kEventDirection[i] < 0 ? (before > 0.0 && after <= 0.0) : (before < 0.0 && after >= 0.0);
}

}  // namespace saunter::sim::detail
