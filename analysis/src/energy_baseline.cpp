#include "saunter/analysis/energy_baseline.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "saunter/analysis/gait_table.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::analysis {

SlopeRange walking_slope_range(const WalkerModel& model) {
  constexpr double deg = std::numbers::pi / 180.0;
  const std::string m = model.name();
  if (m == "arc-foot") return {0.005, 0.2, 0.078};
  if (m == "compass-gait") return {0.5 * deg, 6.0 * deg, 3.0 * deg};
  if (m == "simplest") return {0.002, 0.0195, 0.005};
  return {0.02, 0.35, 0.1};
}

void EnergyScheduleOptions::validate() const {
  if (slope_min) require_valid_slope("slope_min", *slope_min);
  if (slope_max) require_valid_slope("slope_max", *slope_max);
  require_option(std::isfinite(energy_step) && energy_step > 0, "energy_step", format_g(energy_step),
                 "must be finite and > 0");
  require_option(std::isfinite(gain_step) && gain_step > 0, "gain_step", format_g(gain_step), "must be finite and > 0");
  tuning.validate();
}

namespace {

int grid_count(double lo, double hi, double step) {
  return std::max(4, static_cast<int>(std::ceil((hi - lo) / step - 1e-9)) + 1);
}

// Holds each entry that has no gait at the nearest one that has.
std::vector<double> fill_gaps(std::vector<double> v, const std::vector<bool>& have) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (have[i]) continue;
    for (std::size_t d = 1; d < v.size(); ++d) {
      if (i >= d && have[i - d]) { v[i] = v[i - d]; break; }
      if (i + d < v.size() && have[i + d]) { v[i] = v[i + d]; break; }
    }
  }
  return v;
}

std::shared_ptr<const EnergySchedule> build(const ModelPtr& model, const IntegratorOptions& iopt,
                                            const EnergyScheduleOptions& opt, double lo, double hi) {
  const std::vector<double> slopes = slope_grid(lo, hi, grid_count(lo, hi, opt.energy_step));
  GaitTableOptions go;
  go.seed = opt.seed;
  const auto table = passive_gait_table(model, slopes, iopt, go);
  std::vector<double> energy(slopes.size(), 0.0);
  std::vector<bool> have(slopes.size(), false);
  bool any = false;
  for (std::size_t i = 0; i < slopes.size(); ++i) {
    if (!table[i].found) continue;
    energy[i] = model->energy(model->section_to_state(table[i].gait, slopes[i]), slopes[i]);
    have[i] = any = true;
  }
  if (!any)
    throw std::invalid_argument("energy schedule: model " + model->name() + " has no passive period-1 gait on [" +
                                format_g(lo) + ", " + format_g(hi) + "]");
  energy = fill_gaps(std::move(energy), have);
  if (!opt.tune_gain) return std::make_shared<const EnergySchedule>(slopes, energy);

  // Gains tuned on a coarser grid (each tuning is a 1-D minimisation over Newton solves), then
  // interpolated onto the energy grid.
  const std::vector<double> coarse = slope_grid(lo, hi, grid_count(lo, hi, opt.gain_step));
  std::vector<double> k(coarse.size(), 0.0);
  std::vector<bool> tuned(coarse.size(), false);
  bool any_gain = false;
  for (std::size_t j = 0; j < coarse.size(); ++j) {
    // The fine grid's gait nearest this slope seeds the tuning (no search).
    std::size_t near = 0;
    for (std::size_t i = 1; i < slopes.size(); ++i)
      if (std::abs(slopes[i] - coarse[j]) < std::abs(slopes[near] - coarse[j])) near = i;
    if (!table[near].found) continue;
    EnergyTuningOptions t = opt.tuning;
    t.reference_slope = slopes[near];
    t.reference_gait = table[near].gait;
    const EnergyTuning r = tune_energy_shaping(model, coarse[j], iopt, t);
    if (!r.found) continue;
    k[j] = r.parameters.gain;
    tuned[j] = any_gain = true;
  }
  if (!any_gain)
    throw std::invalid_argument("energy schedule: no slope of [" + format_g(lo) + ", " + format_g(hi) +
                                "] has a gain that gives a closed-loop period-1 gait");
  const EnergySchedule coarse_k(coarse, fill_gaps(k, tuned), fill_gaps(k, tuned));
  std::vector<double> gain(slopes.size());
  for (std::size_t i = 0; i < slopes.size(); ++i) gain[i] = coarse_k.gain(slopes[i]);
  return std::make_shared<const EnergySchedule>(slopes, energy, gain);
}

}  // namespace

std::shared_ptr<const EnergySchedule> build_energy_schedule(const ModelPtr& model, const IntegratorOptions& iopt,
                                                            const EnergyScheduleOptions& opt) {
  opt.validate();
  const SlopeRange def = walking_slope_range(*model);
  const double lo = opt.slope_min.value_or(def.lo), hi = opt.slope_max.value_or(def.hi);
  require_option(lo < hi, "slope_min", format_g(lo), "must be below {slope_max} = " + format_g(hi));
  // Built once per model, integrator and options in a process: jobs that make a controller per
  // slope (compare) or per evaluation would otherwise rebuild it every time.
  static std::mutex mu;
  static std::map<std::string, std::shared_ptr<const EnergySchedule>> cache;
  nlohmann::json key = {{"model", model->name()},
                        {"parameters", model->parameters_json()},
                        {"integrator", {to_string(iopt.kind), iopt.rtol, iopt.atol, iopt.t_max.value_or(-1.0),
                                        iopt.min_hip_height.value_or(-1.0), iopt.max_steps}},
                        {"range", {lo, hi, opt.energy_step, opt.gain_step}},
                        {"tune", {opt.tune_gain, opt.tuning.k_max, opt.tuning.u_max, opt.tuning.max_evaluations}},
                        {"seed", opt.seed}};
  const std::string k = key.dump();
  {
    const std::lock_guard<std::mutex> lock(mu);
    if (auto it = cache.find(k); it != cache.end()) return it->second;
  }
  auto s = build(model, iopt, opt, lo, hi);
  const std::lock_guard<std::mutex> lock(mu);
  return cache.emplace(k, std::move(s)).first->second;
}

}  // namespace saunter::analysis
