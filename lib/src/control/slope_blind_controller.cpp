#include "saunter/control/slope_blind_controller.hpp"

#include <nlohmann/json.hpp>

namespace saunter {

SlopeBlindController::SlopeBlindController(std::unique_ptr<Controller> inner, double assumed_slope)
    : inner_(std::move(inner)), slope_(assumed_slope) {}

void SlopeBlindController::begin_step(const StepContext& ctx) {
  inner_->begin_step(StepContext{ctx.section, ctx.state, slope_, ctx.step_index});
}

void SlopeBlindController::torque_gradient(double t, const StateVector& x, double, StateVector& du_dx,
                                           double& du_dslope) const {
  inner_->torque_gradient(t, x, slope_, du_dx, du_dslope);
  du_dslope = 0.0;
}

bool SlopeBlindController::step_torque_gradient(const StepContext& ctx, StateVector& du_ds, double& du_dslope) const {
  const bool has = inner_->step_torque_gradient(StepContext{ctx.section, ctx.state, slope_, ctx.step_index}, du_ds, du_dslope);
  du_dslope = 0.0;
  return has;
}

nlohmann::json SlopeBlindController::describe() const {
  nlohmann::json j = inner_->describe();
  j["preview"] = "none";
  j["assumed_slope"] = slope_;
  return j;
}

std::unique_ptr<Controller> SlopeBlindController::clone() const {
  return std::make_unique<SlopeBlindController>(inner_->clone(), slope_);
}

}  // namespace saunter
