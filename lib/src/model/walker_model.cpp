// The defaults of the parameter derivatives: a model without parameters refuses every direction.
#include "saunter/model/walker_model.hpp"

#include <stdexcept>

namespace saunter {

namespace {

[[noreturn]] void refuse(const WalkerModel& m, const ParameterDirection& d) {
  d.check_names(m.parameter_names(), m.name());  // throws for any name when the model has none
  throw std::invalid_argument("model " + m.name() + ": has no derivatives in its parameters");
}

}  // namespace

std::shared_ptr<const WalkerModel> WalkerModel::moved_along(const ParameterDirection& d, double) const {
  refuse(*this, d);
}
StateVector WalkerModel::dynamics_parameter_derivative(const StateVector&, double, double,
                                                       const ParameterDirection& d) const {
  refuse(*this, d);
}
StateVector WalkerModel::impact_parameter_derivative(const StateVector&, const ParameterDirection& d) const {
  refuse(*this, d);
}
StateVector WalkerModel::section_to_state_parameter_derivative(const StateVector&, double,
                                                               const ParameterDirection& d) const {
  refuse(*this, d);
}
double WalkerModel::heel_strike_guard_parameter_derivative(const StateVector&, const ParameterDirection& d) const {
  refuse(*this, d);
}

}  // namespace saunter
