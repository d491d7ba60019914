#include "saunter/model/simplest_walker.hpp"

#include <numbers>

#include <nlohmann/json.hpp>

#include "detail_validate.hpp"

namespace saunter {

std::vector<std::string> SimplestWalker::state_names() const {
  return {"theta1", "theta2", "dtheta1", "dtheta2"};
}
std::vector<std::string> SimplestWalker::section_names() const { return {"theta", "dtheta"}; }

std::optional<std::string> SimplestWalker::invalid_start(const StateVector& s, double) const {
  if (s.size() != 2) return "the simplest walker's section state has 2 values (theta, dtheta), got " + std::to_string(s.size());
  if (!s.allFinite()) return std::string("section state values must be finite");
  if (!(s[0] > 0.0 && s[0] < std::numbers::pi / 2))
    return "theta = " + format_exact(s[0]) +
           ": a step starts with the stance leg leaning back, 0 < theta < pi/2";
  return std::nullopt;
}

ImpactResult SimplestWalker::impact(const StateVector& pre, const StateVector&, double) const {
  ImpactResult res;
  res.post.resize(4);
  impact_t(pre, res.post);
  res.step_length = std::sin(pre[1]) - std::sin(pre[0]);
  res.energy_loss = kinetic_energy(pre) - kinetic_energy(res.post);
  return res;
}

double SimplestWalker::kinetic_energy(const StateVector& x) const { return 0.5 * x[2] * x[2]; }

SlopePoint SimplestWalker::hip_position(const StateVector& x, const StateVector&) const {
  return {-std::sin(x[0]), std::cos(x[0])};
}

SectionBox SimplestWalker::plausible_section_box(double) const {
  SectionBox b{StateVector(2), StateVector(2)};
  b.lo << 0.02, -0.8;
  b.hi << 0.6, -0.01;
  return b;
}

nlohmann::json SimplestWalker::parameters_json() const {
  return {{"g", 1.0}, {"l", 1.0}, {"note", "scaled: g = l = 1, hip mass 1, foot mass -> 0"}};
}

}  // namespace saunter
