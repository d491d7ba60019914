#pragma once
/// A controller without terrain preview (--preview none): it sees the terrain's mean slope in place
/// of the slope of the step it takes, while the walker's dynamics keep the true slope.
#include <memory>

#include "saunter/control/controller.hpp"

namespace saunter {

class SlopeBlindController final : public Controller {
 public:
  /// `assumed_slope` [rad]: what the inner controller is told at every step.
  SlopeBlindController(std::unique_ptr<Controller> inner, double assumed_slope);

  std::string name() const override { return inner_->name(); }
  void begin_step(const StepContext& ctx) override;
  double torque(double t, const StateVector& x, double) const override { return inner_->torque(t, x, slope_); }
  /// The slope the controller sees does not change with the true slope: du/dslope = 0.
  void torque_gradient(double t, const StateVector& x, double, StateVector& du_dx, double& du_dslope) const override;
  bool step_torque_gradient(const StepContext& ctx, StateVector& du_ds, double& du_dslope) const override;
  bool is_passive() const override { return inner_->is_passive(); }
  std::optional<double> step_torque() const override { return inner_->step_torque(); }
  nlohmann::json describe() const override;
  std::unique_ptr<Controller> clone() const override;

  const Controller& inner() const { return *inner_; }
  double assumed_slope() const { return slope_; }

 private:
  std::unique_ptr<Controller> inner_;
  double slope_;
};

}  // namespace saunter
