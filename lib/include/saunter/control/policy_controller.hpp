#pragma once
/// A policy network as a per-step controller: at each heel strike it sees (section state, slope)
/// and picks the hip torque held over the coming step.
#include <memory>

#include "saunter/control/controller.hpp"
#include "saunter/control/policy_network.hpp"

namespace saunter {

class PolicyController final : public Controller {
 public:
  /// Throws std::invalid_argument if the policy's inputs do not match `section_names` + slope.
  PolicyController(std::shared_ptr<const PolicyNetwork> policy, const std::vector<std::string>& section_names,
                   std::string label = "policy");
  std::string name() const override { return label_; }
  void begin_step(const StepContext& ctx) override;
  double torque(double, const StateVector&, double) const override { return u_; }
  void torque_gradient(double, const StateVector& x, double, StateVector& du_dx, double& du_dslope) const override {
    du_dx.setZero(x.size());
    du_dslope = 0.0;
  }
  bool step_torque_gradient(const StepContext& ctx, StateVector& du_ds, double& du_dslope) const override;
  std::optional<double> step_torque() const override { return u_; }
  nlohmann::json describe() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<PolicyController>(*this); }

 private:
  Eigen::VectorXd input(const StepContext& ctx) const;
  std::shared_ptr<const PolicyNetwork> policy_;
  std::string label_;
  double u_ = 0.0;
};

}  // namespace saunter
