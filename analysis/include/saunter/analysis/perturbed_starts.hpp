#pragma once
/// Seeded starts around a gait: each coordinate scaled by 1 + U(-p, p), drawn again until the
/// state can start a step. One random stream per (seed, stream), so one slope's starts do not
/// depend on another's draws; portable across standard libraries (no std::uniform_real_distribution).
#include <cstdint>
#include <vector>

#include "saunter/model/walker_model.hpp"

namespace saunter::analysis {

/// `count` starts around section state `gait` at `slope`. Throws std::invalid_argument if no valid
/// start is drawn in 1000 tries.
std::vector<StateVector> perturbed_starts(const WalkerModel& model, const StateVector& gait, double slope, int count,
                                          double perturbation, std::uint64_t seed, std::uint64_t stream);

}  // namespace saunter::analysis
