#include "saunter/control/energy_shaping_controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace saunter {

void EnergyShapingParameters::validate() const {
  if (!(std::isfinite(gain) && gain >= 0)) throw std::invalid_argument("energy controller: k must be finite and >= 0");
  if (!std::isfinite(reference_energy)) throw std::invalid_argument("energy controller: E_ref must be finite");
  if (!(std::isfinite(u_max) && u_max > 0)) throw std::invalid_argument("energy controller: umax must be finite and > 0");
}

EnergyShapingController::EnergyShapingController(ModelPtr model, const EnergyShapingParameters& p)
    : model_(std::move(model)), p_(p) {
  p_.validate();
  if (!model_->has_actuator())
    throw std::invalid_argument("energy controller: model " + model_->name() + " has no hip actuator");
}

EnergyShapingController::EnergyShapingController(ModelPtr model, const EnergyShapingParameters& p,
                                                 std::shared_ptr<const EnergySchedule> schedule)
    : EnergyShapingController(std::move(model), p) {
  if (!schedule) throw std::invalid_argument("energy controller: no schedule given");
  schedule_ = std::move(schedule);
}

double EnergyShapingController::reference_energy(double slope) const {
  return schedule_ ? schedule_->reference_energy(slope) : p_.reference_energy;
}

double EnergyShapingController::gain(double slope) const {
  return schedule_ && schedule_->has_gain() ? schedule_->gain(slope) : p_.gain;
}

std::string EnergyShapingController::name() const {
  std::ostringstream os;
  os.precision(10);
  if (!schedule_) {
    os << "energy:k=" << p_.gain << ",eref=" << p_.reference_energy << ",umax=" << p_.u_max;
  } else {
    if (schedule_->has_gain()) os << "energy-best:";
    else os << "energy:k=" << p_.gain << ",";
    os << "scheduled " << schedule_->slope_min() << ".." << schedule_->slope_max() << ",umax=" << p_.u_max;
  }
  return os.str();
}

double EnergyShapingController::torque(double, const StateVector& x, double slope) const {
  const double u = -gain(slope) * (model_->energy(x, slope) - reference_energy(slope)) * model_->hip_rate(x);
  return std::clamp(u, -p_.u_max, p_.u_max);
}

void EnergyShapingController::torque_gradient(double, const StateVector& x, double slope, StateVector& du_dx,
                                              double& du_dslope) const {
  const double k = gain(slope);
  const double dE = model_->energy(x, slope) - reference_energy(slope);
  const double w = model_->hip_rate(x);
  const double u = -k * dE * w;
  if (std::abs(u) >= p_.u_max) {  // saturated: the torque does not move with the state
    du_dx.setZero(x.size());
    du_dslope = 0.0;
    return;
  }
  du_dx = -k * (w * model_->energy_gradient(x, slope) + dE * model_->hip_rate_gradient(x));
  const double h = 1e-6;  // the energy is smooth in the slope; central difference error ~1e-12
  double ddE = (model_->energy(x, slope + h) - model_->energy(x, slope - h)) / (2 * h);
  double dk = 0.0;
  if (schedule_) {
    ddE -= schedule_->reference_energy_derivative(slope);
    if (schedule_->has_gain()) dk = schedule_->gain_derivative(slope);
  }
  du_dslope = -k * w * ddE - dk * dE * w;
}

nlohmann::json EnergyShapingController::describe() const {
  nlohmann::json j{{"type", "energy"}, {"umax", p_.u_max}};
  if (!schedule_) {
    j["k"] = p_.gain;
    j["eref"] = p_.reference_energy;
    j["ref_slope"] = std::isfinite(p_.reference_slope) ? nlohmann::json(p_.reference_slope) : nlohmann::json(nullptr);
    return j;
  }
  j["k"] = schedule_->has_gain() ? nlohmann::json("scheduled") : nlohmann::json(p_.gain);
  j["eref"] = "scheduled: the energy of the passive period-1 gait of the current slope";
  j["schedule"] = {{"slopes", schedule_->slopes()},
                   {"reference_energy", schedule_->reference_energies()},
                   {"gain", schedule_->gains()},
                   {"interpolation", "PCHIP (monotone cubic); end values outside the grid"}};
  return j;
}

}  // namespace saunter
