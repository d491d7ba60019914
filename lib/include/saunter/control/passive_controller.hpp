#pragma once
#include "saunter/control/controller.hpp"

namespace saunter {

/// No hip torque: passive dynamic walking.
class PassiveController final : public Controller {
 public:
  std::string name() const override { return "passive"; }
  double torque(double, const StateVector&, double) const override { return 0.0; }
  bool is_passive() const override { return true; }
  void torque_gradient(double, const StateVector& x, double, StateVector& du_dx, double& du_dslope) const override {
    du_dx.setZero(x.size());
    du_dslope = 0.0;
  }
  std::optional<double> step_torque() const override { return 0.0; }
  nlohmann::json describe() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<PassiveController>(*this); }
};

}  // namespace saunter
