#pragma once
/// Interaction units whose walkers share SIMD lanes: a group of units plays its steps in lock
/// step, and each environment step of the group is one run of an EnsembleStepMap, one unit's
/// walker per lane. What each unit does with its step (actions, rewards, n-step transitions,
/// episodes, noise) is its own, as in InteractionUnit::collect; only the step map is shared.
#include <memory>
#include <span>
#include <vector>

#include "saunter/learn/interaction_unit.hpp"
#include "saunter/sim/ensemble_step_map.hpp"

namespace saunter::learn {

class UnitLanes {
 public:
  /// For groups of up to `group` units of environments with this model and integrator. `lanes` as
  /// for EnsembleStepMap: 1 steps each unit alone on its own step map (the scalar path); 0 picks
  /// the lanes for the group (one register, more where the group fills them). Where the ensemble
  /// cannot take the walkers (another model or integrator, no SIMD on this processor) every unit
  /// steps alone. Throws OptionError("lanes") on a lane count EnsembleStepMap does not allow.
  UnitLanes(const ModelPtr& model, const IntegratorOptions& opt, int lanes, int group);
  ~UnitLanes();
  UnitLanes(UnitLanes&&) noexcept;

  /// The lanes the units step on (1: each alone).
  int lanes() const;

  /// units[k]->collect(steps, out[k], eps[k]) for every k, the units' steps interleaved: step j of
  /// every unit, then step j + 1. A unit's transitions and episodes are what its own collect()
  /// gives, to the rounding of the lanes (the same bits for every lane count above 1 and every
  /// grouping of the units, so runs that split the units differently agree). `out` and `eps` are
  /// appended to, as collect() does; each has one entry per unit.
  void collect(std::span<InteractionUnit* const> units, int steps, std::span<TransitionBatch> out,
               std::span<std::vector<EpisodeRecord>> eps);

 private:
  std::unique_ptr<EnsembleStepMap> ens_;  // null: every unit alone
  std::vector<LaneStart> starts_;
  std::vector<StepResult> results_;
  std::vector<std::size_t> unit_of_lane_;  // the unit whose walker each lane carries
};

}  // namespace saunter::learn
