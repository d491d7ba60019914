#include "saunter/control/passive_controller.hpp"

#include <nlohmann/json.hpp>

namespace saunter {

nlohmann::json PassiveController::describe() const { return {{"type", "passive"}}; }

}  // namespace saunter
