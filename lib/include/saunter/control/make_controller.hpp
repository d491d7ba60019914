#pragma once
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "saunter/control/controller.hpp"
#include "saunter/model/walker_model.hpp"

namespace saunter {

/// The accepted --controller forms, for messages.
const char* controller_forms();

/// A controller from its command-line spelling: passive, torque:U, energy:k=K,eref=E[,umax=U],
/// linear:FILE, policy:FILE. (energy:...,ref=SLOPE and energy-best need a reference gait or a
/// tuning run: saunter::analysis::make_closed_loop handles them.) Throws std::invalid_argument
/// naming the spec and the allowed forms, or if the model has no actuator and the controller is
/// not passive.
std::unique_ptr<Controller> make_controller(const std::string& spec, const ModelPtr& model);
/// Same, for a model the caller keeps alive longer than the controller.
std::unique_ptr<Controller> make_controller(const std::string& spec, const WalkerModel& model);

/// Rethrows a refusal of controller `spec` as OptionError on "controller" (its reason without the
/// parser's own "controller '<spec>'" prefix), so that every front end names its flag.
[[noreturn]] void throw_controller_error(const std::string& spec, const std::invalid_argument& e);

/// "a=1,b=2" -> {a: 1, b: 2}; throws std::invalid_argument naming `what`.
std::map<std::string, double> parse_key_values(const std::string& list, const std::string& what);

}  // namespace saunter
