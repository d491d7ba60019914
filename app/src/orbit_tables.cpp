// The orbit diagram's two CSVs as tables (app::ResultTable): the recorded points and the summary.
#include <cmath>

#include "saunter/app/bifurcation_job.hpp"

namespace saunter::app {

ResultTable orbit_points_table(const WalkerModel& model, const analysis::OrbitDiagram& d) {
  std::vector<double> slope, step_period;
  std::vector<long> step;
  std::vector<StateVector> state;
  std::vector<std::string> status, reason;
  for (const auto& o : d.slopes) {
    if (!o) continue;
    for (std::size_t j = 0; j < o->states.size(); ++j) {
      slope.push_back(o->slope);
      step.push_back(o->first_step + static_cast<long>(j));
      state.push_back(o->states[j]);
      step_period.push_back(o->step_periods[j]);
      status.emplace_back("walked");
      reason.emplace_back("");
    }
    if (o->fell()) {  // the falling step: no section state, its duration until the fall
      slope.push_back(o->slope);
      step.push_back(o->fall_step);
      state.emplace_back();
      step_period.push_back(o->fall_step_period);
      status.emplace_back("fell");
      reason.emplace_back(to_string(o->fall_reason));
    }
  }
  ResultTable t;
  t.add("slope", std::move(slope));
  t.add("step", std::move(step));
  t.add_states(model.section_names(), state);
  t.add("step_period", std::move(step_period));
  t.add("status", std::move(status));
  t.add("fall_reason", std::move(reason));
  return t;
}

ResultTable orbit_summary_table(const analysis::OrbitDiagram& d) {
  std::vector<double> slope, fall_step, period, lyapunov, mean_period, distinct, transient, lyapunov_error,
      lyapunov_steps, gait_rho;
  std::vector<std::string> status, reason, regime, gait;
  std::vector<std::optional<bool>> settled;
  // Counts that do not apply (no fall, no settled period, a fall before the record) are blanks.
  const auto count_if = [](bool applies, long n) { return applies ? static_cast<double>(n) : NAN; };
  for (const auto& o : d.slopes) {
    if (!o) continue;
    slope.push_back(o->slope);
    status.emplace_back(o->fell() ? "fell" : "walked");
    reason.emplace_back(to_string(o->fall_reason));
    fall_step.push_back(count_if(o->fell(), o->fall_step));
    period.push_back(count_if(o->period.has_value(), o->period.value_or(0)));
    lyapunov.push_back(o->lyapunov);
    mean_period.push_back(o->mean_step_period);
    distinct.push_back(count_if(!o->fell(), o->distinct_points));
    regime.push_back(analysis::to_string(analysis::regime(*o)));
    transient.push_back(count_if(o->recorded(), o->transient_steps()));
    settled.push_back(o->recorded() ? std::optional<bool>(o->settled) : std::nullopt);
    lyapunov_error.push_back(o->lyapunov_error);
    lyapunov_steps.push_back(count_if(o->lyapunov_steps > 0, o->lyapunov_steps));
    gait.push_back(analysis::to_string(o->gait));
    gait_rho.push_back(o->gait_spectral_radius);
  }
  ResultTable t;
  // New columns go at the end: scripts and `saunter plot` read the others by name.
  t.add("slope", std::move(slope));
  t.add("status", std::move(status));
  t.add("fall_reason", std::move(reason));
  t.add("fall_step", std::move(fall_step));
  t.add("period_estimate", std::move(period));
  t.add("lyapunov", std::move(lyapunov));
  t.add("mean_step_period", std::move(mean_period));
  t.add("distinct_points", std::move(distinct));
  t.add("regime", std::move(regime));
  t.add("transient_steps", std::move(transient));
  t.add("settled", std::move(settled));
  t.add("lyapunov_error", std::move(lyapunov_error));
  t.add("lyapunov_steps", std::move(lyapunov_steps));
  t.add("gait", std::move(gait));
  t.add("gait_spectral_radius", std::move(gait_rho));
  return t;
}

}  // namespace saunter::app
