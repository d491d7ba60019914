#pragma once
/// Passivity-based energy tracking (Goswami, Espiau and Keramane 1997; Spong et al. 2007):
/// u = -k (E - E_ref) (dtheta2 - dtheta1), saturated at |u| <= u_max. docs/control.md.
#include "saunter/control/controller.hpp"
#include "saunter/model/walker_model.hpp"

namespace saunter {

struct EnergyShapingParameters {
  double gain = 1.0;          ///< k [1/(J s)], >= 0
  double reference_energy = 0.0;  ///< E_ref [J], the energy of the reference gait
  double u_max = 10.0;        ///< torque bound [N m], > 0
  double reference_slope = NAN;   ///< slope of the reference gait, if E_ref came from one (for records)
  void validate() const;
};

class EnergyShapingController final : public Controller {
 public:
  /// The model must outlive the controller (it evaluates the model's energy).
  EnergyShapingController(ModelPtr model, const EnergyShapingParameters& p);
  std::string name() const override;
  double torque(double t, const StateVector& x, double slope) const override;
  void torque_gradient(double t, const StateVector& x, double slope, StateVector& du_dx, double& du_dslope) const override;
  nlohmann::json describe() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<EnergyShapingController>(*this); }
  const EnergyShapingParameters& parameters() const { return p_; }

 private:
  ModelPtr model_;
  EnergyShapingParameters p_;
};

}  // namespace saunter
