#include "saunter/control/policy_controller.hpp"

#include <stdexcept>

namespace saunter {

PolicyController::PolicyController(std::shared_ptr<const PolicyNetwork> policy,
                                   const std::vector<std::string>& section_names, std::string label)
    : policy_(std::move(policy)), label_(std::move(label)) {
  std::vector<std::string> expected = section_names;
  expected.emplace_back("slope");
  if (policy_->inputs != expected) {
    std::string e;
    for (const auto& n : expected) e += (e.empty() ? "" : ",") + n;
    throw std::invalid_argument("policy inputs do not match the model: expected " + e);
  }
}

Eigen::VectorXd PolicyController::input(const StepContext& ctx) const {
  Eigen::VectorXd x(ctx.section.size() + 1);
  x.head(ctx.section.size()) = ctx.section;
  x[ctx.section.size()] = ctx.slope;
  return x;
}

void PolicyController::begin_step(const StepContext& ctx) { u_ = policy_->clamp_torque(policy_->evaluate(input(ctx))); }

bool PolicyController::step_torque_gradient(const StepContext& ctx, StateVector& du_ds, double& du_dslope) const {
  Eigen::VectorXd g;
  const double u = policy_->evaluate(input(ctx), &g);
  if (std::abs(u) >= policy_->u_max) g.setZero();
  const Eigen::Index d = ctx.section.size();
  du_ds = g.head(d);
  du_dslope = g[d];
  return true;
}

nlohmann::json PolicyController::describe() const {
  return {{"type", "policy"}, {"label", label_}, {"u_max", policy_->u_max}, {"model", policy_->model},
          {"layers", policy_->layers.size()}, {"training", policy_->training}};
}

}  // namespace saunter
