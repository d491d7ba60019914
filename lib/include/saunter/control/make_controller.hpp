#pragma once
#include <memory>
#include <string>

#include "saunter/control/controller.hpp"
#include "saunter/model/walker_model.hpp"

namespace saunter {

/// A controller from its command-line spelling: "passive" or "torque:U" (U in N m). Throws
/// std::invalid_argument naming the spec and the allowed forms, or if the model has no actuator and
/// the controller is not passive.
std::unique_ptr<Controller> make_controller(const std::string& spec, const WalkerModel& model);

}  // namespace saunter
