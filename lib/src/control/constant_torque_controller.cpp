#include "saunter/control/constant_torque_controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace saunter {

ConstantTorqueController::ConstantTorqueController(double u) : u_(u) {
  if (!std::isfinite(u)) throw std::invalid_argument("torque must be finite");
}

std::string ConstantTorqueController::name() const {
  std::ostringstream os;
  os.precision(17);
  os << "torque:" << u_;
  return os.str();
}

nlohmann::json ConstantTorqueController::describe() const { return {{"type", "torque"}, {"u", u_}}; }

}  // namespace saunter
