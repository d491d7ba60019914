#include "saunter/control/make_controller.hpp"

#include <stdexcept>

#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/parse_number.hpp"

namespace saunter {

std::unique_ptr<Controller> make_controller(const std::string& spec, const WalkerModel& model) {
  std::unique_ptr<Controller> ctl;
  if (spec == "passive") {
    ctl = std::make_unique<PassiveController>();
  } else if (spec.rfind("torque:", 0) == 0) {
    ctl = std::make_unique<ConstantTorqueController>(parse_double(spec.substr(7), "controller torque:U"));
  } else {
    throw std::invalid_argument("controller '" + spec + "': allowed forms are passive, torque:U");
  }
  if (!model.has_actuator() && !ctl->is_passive())
    throw std::invalid_argument("controller '" + spec + "': model " + model.name() +
                                " has no hip actuator; only passive is allowed");
  return ctl;
}

}  // namespace saunter
