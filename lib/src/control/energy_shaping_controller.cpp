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

std::string EnergyShapingController::name() const {
  std::ostringstream os;
  os.precision(10);
  os << "energy:k=" << p_.gain << ",eref=" << p_.reference_energy << ",umax=" << p_.u_max;
  return os.str();
}

double EnergyShapingController::torque(double, const StateVector& x, double slope) const {
  const double u = -p_.gain * (model_->energy(x, slope) - p_.reference_energy) * model_->hip_rate(x);
  return std::clamp(u, -p_.u_max, p_.u_max);
}

void EnergyShapingController::torque_gradient(double, const StateVector& x, double slope, StateVector& du_dx,
                                              double& du_dslope) const {
  const double dE = model_->energy(x, slope) - p_.reference_energy;
  const double w = model_->hip_rate(x);
  const double u = -p_.gain * dE * w;
  if (std::abs(u) >= p_.u_max) {  // saturated: the torque does not move with the state
    du_dx.setZero(x.size());
    du_dslope = 0.0;
    return;
  }
  du_dx = -p_.gain * (w * model_->energy_gradient(x, slope) + dE * model_->hip_rate_gradient(x));
  const double h = 1e-6;  // the energy is smooth in the slope; central difference error ~1e-12
  du_dslope = -p_.gain * w * (model_->energy(x, slope + h) - model_->energy(x, slope - h)) / (2 * h);
}

nlohmann::json EnergyShapingController::describe() const {
  nlohmann::json j{{"type", "energy"}, {"k", p_.gain}, {"eref", p_.reference_energy}, {"umax", p_.u_max}};
  j["ref_slope"] = std::isfinite(p_.reference_slope) ? nlohmann::json(p_.reference_slope) : nlohmann::json(nullptr);
  return j;
}

}  // namespace saunter
