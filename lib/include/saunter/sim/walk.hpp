#pragma once
/// A multi-step walk: repeated application of the step map with global time and position.
#include <atomic>
#include <vector>

#include "saunter/sim/step_map.hpp"
#include "saunter/sim/terrain.hpp"

namespace saunter {

/// Receives the trajectory of a walk: global time [s], full state, hip position in the slope frame
/// (x from the first contact of the walk), hip torque.
class WalkTrajectorySink {
 public:
  virtual ~WalkTrajectorySink() = default;
  virtual void row(long step, double t, const StateVector& x, SlopePoint hip, double u) = 0;
};

struct WalkOptions {
  long steps = 10;         ///< number of steps to attempt, >= 0
  double sample_dt = 0.0;  ///< trajectory sampling interval [s] (> 0 when a sink is given)
  /// Checked before each step: once set, the walk ends there with WalkResult::stopped (null: never).
  const std::atomic<bool>* stop = nullptr;
  void validate(bool with_trajectory) const;
};

struct WalkStep {
  long step = 0;          ///< 1-based index of the step
  double t_start = 0.0;   ///< global time at the step start [s]
  double x_contact = 0.0; ///< stance contact position along the ground at the step start [m]
  double slope = 0.0;     ///< the slope this step was taken on [rad]
  StepResult result;
};

struct WalkResult {
  std::vector<WalkStep> steps;  ///< every attempted step, the last one possibly a fall
  bool stopped = false;         ///< WalkOptions::stop ended the walk before its steps were done
  bool fell() const { return !steps.empty() && !steps.back().result.walked(); }
  long steps_walked() const { return fell() ? static_cast<long>(steps.size()) - 1 : static_cast<long>(steps.size()); }
};

/// Walks from section state s0 until opt.steps steps are done or the walker falls.
WalkResult walk(StepMap& map, const StateVector& s0, double slope, Controller& ctl,
                const WalkOptions& opt, WalkTrajectorySink* sink = nullptr);
/// The same on rough terrain: each step's slope is terrain.next(), drawn before the step (the start
/// is checked at the first one). Positions add up the step lengths along each step's ground, and a
/// sample's hip height is measured from its own step's ground.
WalkResult walk(StepMap& map, const StateVector& s0, TerrainStream& terrain, Controller& ctl,
                const WalkOptions& opt, WalkTrajectorySink* sink = nullptr);

}  // namespace saunter
