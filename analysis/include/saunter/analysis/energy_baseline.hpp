#pragma once
/// The fair energy-shaping baseline for jobs that span slopes: the reference energy of the passive
/// period-1 gait of each slope (a gait table continued along a fine grid), and optionally the gain
/// tuned per slope (tune_energy_shaping on a coarser grid), as an EnergySchedule. Built once per
/// model, integrator and options in a process, then shared.
#include <cstdint>
#include <memory>
#include <optional>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/control/energy_schedule.hpp"

namespace saunter::analysis {

/// The slopes over which a model walks passively [rad]: where continuation and the schedules
/// look by default (arc-foot 0.005..0.2, compass-gait 0.5..6 degrees, simplest 0.002..0.0195,
/// rimless 0.02..0.35), with the slope the searches start from.
struct SlopeRange {
  double lo = 0.0, hi = 0.0, start = 0.0;
};
SlopeRange walking_slope_range(const WalkerModel& model);

struct EnergyScheduleOptions {
  std::optional<double> slope_min, slope_max;  ///< default: walking_slope_range()
  double energy_step = 0.0025;  ///< grid spacing of E_ref [rad]
  bool tune_gain = false;       ///< also tune k per slope (energy-best over slopes)
  double gain_step = 0.01;      ///< grid spacing of the tuned gains [rad] (interpolated onto the E_ref grid)
  /// k_max, u_max of the tuned gains. k_max is 1 here (50 for one slope): the best gains are 0.002
  /// to 0.05 on the arc-foot walker's walking range, and large ones make the saturated loop
  /// bang-bang, stiff and slow to integrate at the low slopes where nothing is gained.
  EnergyTuningOptions tuning = [] {
    EnergyTuningOptions t;
    t.k_max = 1.0;
    return t;
  }();
  std::uint64_t seed = 1;       ///< of the passive gait search that seeds the table
  void validate() const;
};

/// The schedule; throws std::invalid_argument if no slope of the range has a passive period-1 gait.
/// Grid slopes without one hold the nearest gait's energy (and gain).
std::shared_ptr<const EnergySchedule> build_energy_schedule(const ModelPtr& model, const IntegratorOptions& iopt,
                                                            const EnergyScheduleOptions& opt = {});

}  // namespace saunter::analysis
