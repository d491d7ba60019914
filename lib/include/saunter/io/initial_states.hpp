#pragma once
/// Table 3 of the seed: the arc-foot walker's initial section states with their slopes.
#include <optional>
#include <string>
#include <vector>

#include "saunter/model/state_vector.hpp"

namespace saunter {

struct NamedInitialState {
  std::string name;     ///< "a" or "b"
  StateVector section;  ///< (theta1 [rad], dtheta1 [rad/s], dtheta2 [rad/s])
  double slope = 0.0;   ///< [rad]
};

/// States a and b (also in data/initial_states.csv; a test keeps the two equal).
const std::vector<NamedInitialState>& table3_states();
/// The named Table 3 state, or nothing.
std::optional<NamedInitialState> find_table3_state(const std::string& name);

}  // namespace saunter
