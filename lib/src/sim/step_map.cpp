#include "saunter/sim/step_map.hpp"

#include <stdexcept>

#include "saunter/control/controller.hpp"
#include "saunter/sim/sundials_swing_integrator.hpp"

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
  r.start = x0;
  const StateVector s0 = model_->state_to_section(x0);
  ctl.begin_step(StepContext{s0, x0, slope, step_index});
  const SwingResult sw = integrator_->integrate(x0, slope, ctl, sampling);
  r.reason = sw.reason;
  r.pre_impact = sw.x;
  r.duration = sw.t;
  r.work = sw.work;
  r.effort = sw.effort;
  r.n_steps = sw.n_steps;
  r.n_evals = sw.n_evals;
  if (!r.walked()) return r;
  const ImpactResult imp = model_->impact(sw.x, x0, slope);
  r.post_impact = imp.post;
  r.step_length = imp.step_length;
  r.energy_loss = imp.energy_loss;
  r.section = model_->state_to_section(imp.post);
  return r;
}

}  // namespace saunter
