#include "saunter/learn/unit_lanes.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "saunter/control/constant_torque_controller.hpp"

namespace saunter::learn {
namespace {

// The lanes a group of units steps on when the user left the choice to us: one register (even for
// a group of one: whether the units go on lanes is the caller's choice, and a unit must give the
// same bits in every group), more only where the group fills them; never more than the ensemble's
// default.
int lanes_for_group(int group) {
  const int most = resolve_lanes(0);
  int best = 1;
  for (int l : allowed_lane_counts())
    if (l > 1 && l <= most && (best == 1 || l <= group)) best = l;
  return best;
}

}  // namespace

UnitLanes::UnitLanes(const ModelPtr& model, const IntegratorOptions& opt, int lanes, int group) {
  validate_lanes(lanes);
  if (group < 1) throw std::invalid_argument("UnitLanes: a group has at least one unit, got " + std::to_string(group));
  const int l = lanes == 0 ? lanes_for_group(group) : lanes;
  // The units' controllers hold a constant torque over each step (WalkingEnv::begin_step).
  const ConstantTorqueController probe(0.0);
  if (l > 1 && EnsembleStepMap::supports(*model, probe, opt, l)) {
    ens_ = std::make_unique<EnsembleStepMap>(model, opt, l, /*controlled=*/true);
    unit_of_lane_.assign(static_cast<std::size_t>(l), 0);
  }
}

UnitLanes::~UnitLanes() = default;
UnitLanes::UnitLanes(UnitLanes&&) noexcept = default;

int UnitLanes::lanes() const { return ens_ ? ens_->lanes() : 1; }

void UnitLanes::collect(std::span<InteractionUnit* const> units, int steps, std::span<TransitionBatch> out,
                        std::span<std::vector<EpisodeRecord>> eps) {
  if (out.size() != units.size() || eps.size() != units.size())
    throw std::logic_error("UnitLanes::collect: one batch and one episode list per unit");
  if (!ens_) {
    for (std::size_t k = 0; k < units.size(); ++k) units[k]->collect(steps, out[k], eps[k]);
    return;
  }
  const std::size_t n = units.size();
  starts_.resize(n);
  results_.resize(n);
  for (int j = 0; j < steps; ++j) {
    for (std::size_t k = 0; k < n; ++k) starts_[k] = units[k]->begin_step();
    std::size_t next = 0;
    ens_->run(
        [&](int lane) -> std::optional<LaneStart> {
          if (next == n) return std::nullopt;
          unit_of_lane_[static_cast<std::size_t>(lane)] = next;
          return starts_[next++];
        },
        [&](int lane, const StepResult& r) {
          results_[unit_of_lane_[static_cast<std::size_t>(lane)]] = r;
          return false;  // one step: the unit picks the next torque
        });
    for (std::size_t k = 0; k < n; ++k) units[k]->finish_step(results_[k], out[k], eps[k]);
  }
}

}  // namespace saunter::learn
