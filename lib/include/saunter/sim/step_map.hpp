#pragma once
/// The step-to-step (Poincare) map: a section state just after heel strike to the next one.
#include <memory>

#include "saunter/model/fall_reason.hpp"
#include "saunter/model/walker_model.hpp"
#include "saunter/sim/swing_integrator.hpp"

namespace saunter {

class Controller;

/// One step of a walk.
struct StepResult {
  FallReason reason = FallReason::none;  ///< none: walked (a heel strike ended the step)
  bool walked() const { return reason == FallReason::none; }
  StateVector start;        ///< full state at the step start
  StateVector pre_impact;   ///< full state at the heel strike (or where it fell)
  StateVector post_impact;  ///< full state after impact and leg swap (if walked)
  StateVector section;      ///< the next section state (if walked)
  double duration = 0.0;    ///< step period [s]
  double step_length = 0.0; ///< contact-to-contact distance along the slope [m] (if walked)
  double energy_loss = 0.0; ///< kinetic energy lost at impact [J] (if walked)
  double work = 0.0;        ///< actuator work over the step [J]
  double effort = 0.0;      ///< integral of u^2 over the step
  long n_steps = 0;         ///< integrator steps
  long n_evals = 0;         ///< right-hand-side evaluations
};

/// One step with the exact first derivatives of the step map P (variational equations, saltation
/// at the heel strike, Jacobian of the impact map). Derivatives are set only if the step walked.
struct StepJacobian {
  StepResult result;
  StateMatrix dP_ds;      ///< dP/ds, section_dim square
  StateVector dP_du;      ///< dP/du for a constant hip-torque offset u held over the step
  StateVector dP_dslope;  ///< dP/dslope
  StateVector dT_ds;      ///< gradient of the step period in s
  double dT_du = 0.0, dT_dslope = 0.0;
  /// dP/dt and dT/dt along a direction of the model's parameters (step_with_parameter_jacobian()
  /// only; empty and 0 otherwise).
  StateVector dP_dparam;
  double dT_dparam = 0.0;
};

/// P: section state -> section state, for one model, integrator and accuracy. Holds its own
/// integrator, so it is per-thread; the model is shared.
class StepMap {
 public:
  StepMap(ModelPtr model, const IntegratorOptions& opt = {});

  const WalkerModel& model() const { return *model_; }
  const ModelPtr& model_ptr() const { return model_; }
  const IntegratorOptions& options() const { return opt_; }

  /// One step from section state s at slope [rad]. Calls ctl.begin_step() first. An invalid start
  /// throws std::invalid_argument (check model().invalid_start() to avoid it).
  StepResult step(const StateVector& s, double slope, Controller& ctl, long step_index = 0,
                  const Sampling* sampling = nullptr);
  /// One step with the Jacobians of P (throws like step()).
  StepJacobian step_with_jacobian(const StateVector& s, double slope, Controller& ctl, long step_index = 0);
  /// step_with_jacobian() and also dP/dt, dT/dt along the direction d of the model's parameters
  /// (exact: the variational equations carry the parameter's sensitivity, and the impact, guard
  /// and section map their parameter derivatives). Its own integrator, kept for the last d, so
  /// step() and step_with_jacobian() pay nothing for it. Throws std::invalid_argument naming an
  /// unknown parameter (and the allowed names) or the sundials integrator.
  StepJacobian step_with_parameter_jacobian(const StateVector& s, double slope, const ParameterDirection& d,
                                            Controller& ctl, long step_index = 0);
  /// One step from a full state on the section (same as step() after section_to_state()).
  StepResult step_from_state(const StateVector& x0, double slope, Controller& ctl, long step_index = 0,
                             const Sampling* sampling = nullptr);

 private:
  // One swing phase and the impact, shared by step_from_state() and step_with_jacobian().
  void run_step(SwingIntegrator& integrator, const StateVector& x0, double slope, Controller& ctl, long step_index,
                const Sampling* sampling, StepResult& r, SwingResult& sw) const;
  // The step and its Jacobians on `integrator` (with d: also the parameter derivatives).
  StepJacobian jacobian_step(SwingIntegrator& integrator, const StateVector& s, double slope, Controller& ctl,
                             long step_index, const ParameterDirection* d) const;

  ModelPtr model_;
  IntegratorOptions opt_;
  std::unique_ptr<SwingIntegrator> integrator_;
  std::unique_ptr<SwingIntegrator> sensitivity_integrator_;  // made on first use
  std::unique_ptr<SwingIntegrator> parameter_integrator_;    // for parameter_direction_, on first use
  ParameterDirection parameter_direction_;
};

}  // namespace saunter
