#include "saunter/control/linear_feedback_controller.hpp"

#include "saunter/util/json_file.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "saunter/util/atomic_file.hpp"

namespace saunter {

void LinearFeedbackParameters::validate() const {
  if (gain.size() == 0 || gain.size() != s_star.size())
    throw std::invalid_argument("linear feedback: K and s_star must have the same, non-zero length");
  if (!std::isfinite(u0) || !gain.allFinite() || !s_star.allFinite())
    throw std::invalid_argument("linear feedback: u0, K and s_star must be finite");
  if (!(std::isfinite(u_max) && u_max > 0)) throw std::invalid_argument("linear feedback: u_max must be finite and > 0");
}

namespace {
StateVector vector_field(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array()) throw std::invalid_argument(where + ": missing array '" + key + "'");
  const auto& a = j[key];
  if (a.size() == 0 || a.size() > static_cast<std::size_t>(kMaxStateDim))
    throw std::invalid_argument(where + ": '" + key + "' must have 1 to " + std::to_string(kMaxStateDim) + " entries");
  StateVector v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) throw std::invalid_argument(where + ": '" + key + "' entries must be numbers");
    v[static_cast<Eigen::Index>(i)] = a[i].get<double>();
  }
  return v;
}
}  // namespace

LinearFeedbackParameters LinearFeedbackParameters::load(const std::filesystem::path& file) {
  const std::string where = "linear feedback file " + file.string();
  const nlohmann::json j = read_json_file(file, where);
  if (!j.is_object()) throw std::invalid_argument(where + ": must hold one JSON object");
  LinearFeedbackParameters p;
  with_json_fields(where, [&] {
    if (j.value("type", "") != "linear") throw std::invalid_argument(where + ": \"type\" must be \"linear\"");
    p.u0 = j.value("u0", 0.0);
    p.u_max = j.value("u_max", 10.0);
    p.gain = vector_field(j, "K", where);
    p.s_star = vector_field(j, "s_star", where);
  });
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  return p;
}

void LinearFeedbackParameters::save(const std::filesystem::path& file) const {
  validate();
  nlohmann::json j{{"type", "linear"}, {"u0", u0}, {"u_max", u_max}};
  j["K"] = std::vector<double>(gain.data(), gain.data() + gain.size());
  j["s_star"] = std::vector<double>(s_star.data(), s_star.data() + s_star.size());
  write_file_atomically(file, j.dump(2) + "\n");
}

LinearFeedbackController::LinearFeedbackController(const LinearFeedbackParameters& p) : p_(p) { p_.validate(); }

double LinearFeedbackController::law(const StateVector& s) const {
  if (s.size() != p_.gain.size())
    throw std::invalid_argument("linear feedback: K has " + std::to_string(p_.gain.size()) +
                                " entries but the model's section state has " + std::to_string(s.size()));
  return p_.u0 + p_.gain.dot(s - p_.s_star);
}

void LinearFeedbackController::begin_step(const StepContext& ctx) { u_ = std::clamp(law(ctx.section), -p_.u_max, p_.u_max); }

bool LinearFeedbackController::step_torque_gradient(const StepContext& ctx, StateVector& du_ds, double& du_dslope) const {
  du_dslope = 0.0;
  if (std::abs(law(ctx.section)) >= p_.u_max) du_ds.setZero(ctx.section.size());
  else du_ds = p_.gain;
  return true;
}

nlohmann::json LinearFeedbackController::describe() const {
  nlohmann::json j{{"type", "linear"}, {"u0", p_.u0}, {"u_max", p_.u_max}};
  j["K"] = std::vector<double>(p_.gain.data(), p_.gain.data() + p_.gain.size());
  j["s_star"] = std::vector<double>(p_.s_star.data(), p_.s_star.data() + p_.s_star.size());
  return j;
}

}  // namespace saunter
