#pragma once
/// Passivity-based energy tracking (Goswami, Espiau and Keramane 1997; Spong et al. 2007):
/// u = -k (E - E_ref) (dtheta2 - dtheta1), saturated at |u| <= u_max. docs/control.md.
/// E_ref (and k) are constants, or follow the slope through an EnergySchedule (the energy of the
/// passive gait of the current slope: the fair baseline over many slopes).
#include <memory>

#include "saunter/control/controller.hpp"
#include "saunter/control/energy_schedule.hpp"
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
  /// E_ref from `schedule` at the current slope; k from it too if it has gains, else p.gain
  /// (p.reference_energy is unused).
  EnergyShapingController(ModelPtr model, const EnergyShapingParameters& p, std::shared_ptr<const EnergySchedule> schedule);
  std::string name() const override;
  double torque(double t, const StateVector& x, double slope) const override;
  void torque_gradient(double t, const StateVector& x, double slope, StateVector& du_dx, double& du_dslope) const override;
  nlohmann::json describe() const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<EnergyShapingController>(*this); }
  const EnergyShapingParameters& parameters() const { return p_; }
  const EnergySchedule* schedule() const { return schedule_.get(); }
  /// E_ref and k at `slope` (the constants, or the schedule's values).
  double reference_energy(double slope) const;
  double gain(double slope) const;

 private:
  ModelPtr model_;
  EnergyShapingParameters p_;
  std::shared_ptr<const EnergySchedule> schedule_;  // shared by clones; immutable
};

}  // namespace saunter
