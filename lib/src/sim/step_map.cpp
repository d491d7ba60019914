#include "saunter/sim/step_map.hpp"

#include <stdexcept>

#include "saunter/control/controller.hpp"
#include "saunter/sim/swing_integrator.hpp"

namespace saunter {

StepMap::StepMap(ModelPtr model, const IntegratorOptions& opt)
    : model_(std::move(model)), opt_(opt) {
  opt_.validate();
  integrator_ = make_swing_integrator(model_, opt_);
}

StepResult StepMap::step(const StateVector& s, double slope, Controller& ctl, long step_index,
                         const Sampling* sampling) {
  if (auto why = model_->invalid_start(s, slope)) throw std::invalid_argument("invalid start state: " + *why);
  return step_from_state(model_->section_to_state(s, slope), slope, ctl, step_index, sampling);
}

StepResult StepMap::step_from_state(const StateVector& x0, double slope, Controller& ctl,
                                    long step_index, const Sampling* sampling) {
  StepResult r;
  SwingResult sw;
  run_step(*integrator_, x0, slope, ctl, step_index, sampling, r, sw);
  return r;
}

void StepMap::run_step(SwingIntegrator& integrator, const StateVector& x0, double slope, Controller& ctl,
                       long step_index, const Sampling* sampling, StepResult& r, SwingResult& sw) const {
  r.start = x0;
  ctl.begin_step(StepContext{model_->state_to_section(x0), x0, slope, step_index});
  sw = integrator.integrate(x0, slope, ctl, sampling);
  r.reason = sw.reason;
  r.pre_impact = sw.x;
  r.duration = sw.t;
  r.work = sw.work;
  r.effort = sw.effort;
  r.n_steps = sw.n_steps;
  r.n_evals = sw.n_evals;
  if (!r.walked()) return;
  const ImpactResult imp = model_->impact(sw.x, x0, slope);
  r.post_impact = imp.post;
  r.step_length = imp.step_length;
  r.energy_loss = imp.energy_loss;
  r.section = model_->state_to_section(imp.post);
}

StepJacobian StepMap::step_with_jacobian(const StateVector& s, double slope, Controller& ctl, long step_index) {
  if (auto why = model_->invalid_start(s, slope)) throw std::invalid_argument("invalid start state: " + *why);
  if (!sensitivity_integrator_) sensitivity_integrator_ = make_swing_integrator(model_, opt_, true);
  return jacobian_step(*sensitivity_integrator_, s, slope, ctl, step_index, nullptr);
}

StepJacobian StepMap::step_with_parameter_jacobian(const StateVector& s, double slope, const ParameterDirection& d,
                                                   Controller& ctl, long step_index) {
  d.check_names(model_->parameter_names(), model_->name());
  if (auto why = model_->invalid_start(s, slope)) throw std::invalid_argument("invalid start state: " + *why);
  if (!parameter_integrator_ || parameter_direction_.weights != d.weights) {
    parameter_integrator_ = make_swing_integrator(model_, opt_, true, &d);
    parameter_direction_ = d;
  }
  return jacobian_step(*parameter_integrator_, s, slope, ctl, step_index, &d);
}

StepJacobian StepMap::jacobian_step(SwingIntegrator& integrator, const StateVector& s, double slope, Controller& ctl,
                                    long step_index, const ParameterDirection* d) const {
  const WalkerModel& m = *model_;
  const StateVector x0 = m.section_to_state(s, slope);
  StepJacobian J;
  SwingResult sw;
  run_step(integrator, x0, slope, ctl, step_index, nullptr, J.result, sw);
  if (!J.result.walked()) return J;

  // Saltation: the heel-strike time moves with the start, dT = -(grad g . dx) / (grad g . f).
  const SwingSensitivity& sens = *sw.sensitivity;
  const StateVector g = m.heel_strike_guard_gradient(sw.x);
  const double gf = g.dot(sens.f_end);
  const StateMatrix Jsigma = m.section_to_state_jacobian(s, slope);
  const StateMatrix phi_s = sens.phi * Jsigma;  // dx(T)/ds at fixed T
  J.dT_ds = -(g.transpose() * phi_s).transpose() / gf;
  J.dT_du = -g.dot(sens.phi_u) / gf;
  J.dT_dslope = -g.dot(sens.phi_slope) / gf;
  const StateMatrix dx_ds = phi_s + sens.f_end * J.dT_ds.transpose();
  const StateVector dx_du = sens.phi_u + sens.f_end * J.dT_du;
  const StateVector dx_dslope = sens.phi_slope + sens.f_end * J.dT_dslope;
  // Through the impact map and back to section coordinates.
  const StateMatrix M = m.state_to_section_jacobian(J.result.post_impact) * m.impact_jacobian(sw.x);
  J.dP_ds = M * dx_ds;
  J.dP_du = M * dx_du;
  J.dP_dslope = M * dx_dslope;
  if (d) {
    // The start moves with the parameter through the section map, the end through the flow; the
    // guard and the impact depend on it directly.
    const StateVector dx_fixed = sens.phi * m.section_to_state_parameter_derivative(s, slope, *d) + sens.phi_param;
    J.dT_dparam = -(g.dot(dx_fixed) + m.heel_strike_guard_parameter_derivative(sw.x, *d)) / gf;
    const StateVector dx_dparam = dx_fixed + sens.f_end * J.dT_dparam;
    J.dP_dparam = m.state_to_section_jacobian(J.result.post_impact) *
                  (m.impact_jacobian(sw.x) * dx_dparam + m.impact_parameter_derivative(sw.x, *d));
  }
  // A per-step controller's torque depends on the step start: chain rule through u(s, slope).
  StateVector du_ds;
  double du_dslope = 0.0;
  if (ctl.step_torque_gradient(StepContext{s, x0, slope, step_index}, du_ds, du_dslope)) {
    J.dP_ds += J.dP_du * du_ds.transpose();
    J.dP_dslope += J.dP_du * du_dslope;
    J.dT_ds += J.dT_du * du_ds;
    J.dT_dslope += J.dT_du * du_dslope;
  }
  return J;
}

}  // namespace saunter
