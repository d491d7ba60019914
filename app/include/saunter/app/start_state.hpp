#pragma once
/// Where a walk starts: a section state with its slope, named the way users name it ("a" and "b"
/// of the seed's Table 3, a model's default gait, or values).
#include <optional>
#include <string>

#include "saunter/model/walker_model.hpp"

namespace saunter::app {

/// A start for a walk: section state, slope [rad] and where they came from (for meta.json).
struct StartState {
  StateVector section;
  double slope = 0.0;
  std::string source;
};

/// The start a model walks from when none is named: a state on or near its period-1 gait
/// (arc-foot: Table 3 state a; compass-gait: its gait at 3 degrees; simplest: Garcia's long-period
/// gait at 0.009; rimless: the analytic steady rolling at 0.1).
StartState default_start(const WalkerModel& m);

/// The start named `init`: "default", "a" or "b" (seed Table 3, with its slope), or "v1,v2,..." (a
/// section state). `slope` overrides the start's slope; with values it is required unless
/// `slope_required` is false (the slope is then 0: for jobs that sweep the slope). Checks the slope
/// and that the state can start a step. Throws OptionError on field `init_field` (or "slope").
StartState resolve_start(const std::string& init, const std::optional<double>& slope, const WalkerModel& m,
                         bool slope_required = true, const std::string& init_field = "init");

/// "v1,v2,..." as a section state of `m` (OptionError on `field` if malformed or of the wrong size).
StateVector parse_section_state(const std::string& text, const WalkerModel& m, const std::string& field);

}  // namespace saunter::app
