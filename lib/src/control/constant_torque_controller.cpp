#include "saunter/control/constant_torque_controller.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "saunter/util/format.hpp"

namespace saunter {

ConstantTorqueController::ConstantTorqueController(double u) : u_(u) {
  if (!std::isfinite(u)) throw std::invalid_argument("torque must be finite");
}

std::string ConstantTorqueController::name() const {
  return "torque:" + format_exact(u_);
}

nlohmann::json ConstantTorqueController::describe() const { return {{"type", "torque"}, {"u", u_}}; }

}  // namespace saunter
