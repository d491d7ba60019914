#include "saunter/model/rimless_wheel.hpp"

#include <numbers>

#include <nlohmann/json.hpp>

#include "detail_validate.hpp"

namespace saunter {

void RimlessWheelParameters::validate() const {
  detail::require_positive("l", l);
  detail::require_positive("g", g);
  detail::require(std::isfinite(alpha) && alpha > 0.0 && alpha < std::numbers::pi / 4, "alpha", alpha,
                  "in (0, pi/4) (at least 5 spokes, so that impacts lose energy)");
}

RimlessWheel::RimlessWheel(const RimlessWheelParameters& p) : p_(p) {
  p_.validate();
  g_over_l_ = p_.g / p_.l;
}

double RimlessWheel::analytic_omega(double slope) const {
  return std::cos(2 * p_.alpha) / std::sin(2 * p_.alpha) *
         std::sqrt(4.0 * g_over_l_ * std::sin(p_.alpha) * std::sin(slope));
}
double RimlessWheel::analytic_multiplier() const {
  const double c = std::cos(2 * p_.alpha);
  return c * c;
}

std::vector<std::string> RimlessWheel::state_names() const { return {"theta", "dtheta"}; }
std::vector<std::string> RimlessWheel::section_names() const { return {"omega"}; }

std::optional<std::string> RimlessWheel::invalid_start(const StateVector& s, double) const {
  if (s.size() != 1) return "the rimless wheel's section state has 1 value (omega), got " + std::to_string(s.size());
  if (!s.allFinite()) return std::string("section state values must be finite");
  return std::nullopt;
}

ImpactResult RimlessWheel::impact(const StateVector& pre, const StateVector&, double) const {
  ImpactResult res;
  res.post.resize(2);
  impact_t(pre, res.post);
  res.step_length = 2.0 * p_.l * std::sin(p_.alpha);
  res.energy_loss = kinetic_energy(pre) - kinetic_energy(res.post);
  return res;
}

double RimlessWheel::kinetic_energy(const StateVector& x) const { return 0.5 * p_.l * p_.l * x[1] * x[1]; }

SlopePoint RimlessWheel::hip_position(const StateVector& x, const StateVector&) const {
  return {-p_.l * std::sin(x[0]), p_.l * std::cos(x[0])};  // the contact point is fixed in a step
}

SectionBox RimlessWheel::plausible_section_box(double) const {
  SectionBox b{StateVector(1), StateVector(1)};
  b.lo << 0.0;
  b.hi << 3.0 * std::sqrt(g_over_l_);
  return b;
}

nlohmann::json RimlessWheel::parameters_json() const {
  return {{"l", p_.l}, {"alpha", p_.alpha}, {"g", p_.g}, {"mass", 1.0}};
}

}  // namespace saunter
