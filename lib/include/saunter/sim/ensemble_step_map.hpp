#pragma once
/// The step map on SIMD lanes: many independent walkers stepped at once, one per lane of the same
/// DOP853 pair as the scalar fast path (same tolerances, per-lane step size and error control, the
/// heel strike located per lane on the dense output, the impact per lane). A lane whose walker
/// has finished takes the next job at once, so lanes never idle while work remains. For arc-foot
/// walkers (and the compass gait, the same model), passive or under a controller that holds its
/// torque over each step (Controller::step_torque: constant torques, per-step laws, policies);
/// everything else stays on StepMap.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"
#include "saunter/sim/step_map.hpp"

namespace saunter {

class Controller;

/// The walker a lane takes: a section state and its slope [rad] (lanes may differ in slope), and
/// its controller (owned by the caller; null: passive). Walkers may share one: at each step start
/// the lane calls begin_step() and reads step_torque() at once, so a controller whose torque
/// depends only on that step start (per-step laws, policies) serves any number of lanes, as one
/// serves a loop of walks on StepMap. A controller with per-walk state needs one per walker.
struct LaneStart {
  StateVector section;
  double slope = 0.0;
  Controller* controller = nullptr;
  /// A walk already under way: a full state (non-empty: the step starts from it, as
  /// StepMap::step_from_state does, with no check and `section` unused) and the index of the step
  /// it starts (the walker's step_index in begin_step; later steps count on from it).
  StateVector state{};
  long step_index = 0;
};

/// Doubles per SIMD register of the ensemble's active target (active_simd_target(): 8 on AVX-512, 4
/// on AVX2, 2 on SSE2), or 0 when it is scalar (then only the scalar path runs).
int simd_lane_width();
/// The lane counts `lanes` may take: 1 (the scalar path), then simd_lane_width() x {1, 2, 4}.
std::vector<int> allowed_lane_counts();
/// 0 -> the default: 8 lanes on every SIMD target (the same results on each), 1 without SIMD;
/// others unchanged.
int resolve_lanes(int lanes);
/// Throws OptionError("lanes", ...) naming the allowed values unless lanes is 0 or allowed.
void validate_lanes(int lanes);
/// Walkers per work item when `count` of them go to `threads` (resolved, >= 1) threads on `lanes`
/// lanes: four per lane, fewer where the items would leave threads without one; 1 when lanes is 1.
long lane_block(long count, int threads, int lanes);

class EnsembleStepMap {
 public:
  /// Next job for `lane`, or nullopt when the queue is empty (the lane then idles until run ends).
  using NextJob = std::function<std::optional<LaneStart>(int lane)>;
  /// Called after every step of a lane's walker (in lane order within a round, never
  /// concurrently): true steps it again from r.section (which must be a valid start), false ends
  /// the walker and the lane takes the next job.
  using OnStep = std::function<bool(int lane, const StepResult& r)>;

  /// Whether run() can take walkers of this model, controller and integrator with `lanes` lanes
  /// (after resolve_lanes): the fast integrator, an ArcFootBiped, a controller that is passive or
  /// holds its torque over a step (step_torque()), lanes > 1.
  static bool supports(const WalkerModel& model, const Controller& ctl, const IntegratorOptions& opt, int lanes);

  /// Throws std::invalid_argument unless supports(). `controlled`: the walkers may have torques,
  /// so each lane also integrates the work and effort quadratures (as the scalar path does);
  /// false: passive walkers only, x alone (a start whose controller gives a torque throws).
  EnsembleStepMap(ModelPtr model, const IntegratorOptions& opt, int lanes, bool controlled = false);
  ~EnsembleStepMap();
  EnsembleStepMap(const EnsembleStepMap&) = delete;
  EnsembleStepMap& operator=(const EnsembleStepMap&) = delete;

  int lanes() const;
  const WalkerModel& model() const { return *model_; }

  /// Steps walkers until no lane has one and next() has none left. Each step's StepResult is what
  /// StepMap::step gives from the same start with the same controller, to the integrator's rounding
  /// (work and effort are zero unless `controlled`). Each step starts with the controller's
  /// begin_step, as StepMap's (step_index counts the walker's steps from 0). A start that is not
  /// valid, or a controller without step_torque(), throws std::invalid_argument.
  /// `from_post_impact`: a walker's next step starts from r.post_impact, as a chain of
  /// StepMap::step_from_state does (the walk of an orbit diagram), instead of from r.section.
  void run(const NextJob& next, const OnStep& on_step, bool from_post_impact = false);
  /// Called from on_step (returning true): lane `lane`'s walker takes its next step on `slope` [rad]
  /// instead of the slope of the step just taken (rough terrain: each step's slope, drawn before it).
  void set_next_slope(int lane, double slope);

  class Engine;  // the lanes of one SIMD width (private, src/sim/detail)

 private:
  ModelPtr model_;
  std::unique_ptr<Engine> engine_;
};

}  // namespace saunter
