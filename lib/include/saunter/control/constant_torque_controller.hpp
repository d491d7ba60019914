#pragma once
#include "saunter/control/controller.hpp"

namespace saunter {

/// A constant hip torque u [N m] on every step (+u on the swing leg, -u on the stance leg).
class ConstantTorqueController final : public Controller {
 public:
  /// Throws std::invalid_argument if u is not finite.
  explicit ConstantTorqueController(double u);
  std::string name() const override;
  double torque(double, const StateVector&, double) const override { return u_; }
  bool is_passive() const override { return u_ == 0.0; }
  void torque_gradient(double, const StateVector& x, double, StateVector& du_dx, double& du_dslope) const override {
    du_dx.setZero(x.size());
    du_dslope = 0.0;
  }
  std::optional<double> step_torque() const override { return u_; }
  nlohmann::json describe() const override;
  std::unique_ptr<Controller> clone() const override {
    return std::make_unique<ConstantTorqueController>(*this);
  }
  double value() const { return u_; }

 private:
  double u_;
};

}  // namespace saunter
