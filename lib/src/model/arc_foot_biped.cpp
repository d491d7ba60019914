#include "saunter/model/arc_foot_biped.hpp"

#include <numbers>

#include <nlohmann/json.hpp>

#include "detail_validate.hpp"

namespace saunter {

void ArcFootParameters::validate() const {
  using detail::require;
  detail::require_positive("m1", m1);
  detail::require_positive("m2", m2);
  detail::require_nonnegative("r", r);
  detail::require_positive("l1", l1);
  detail::require_positive("l2", l2);
  detail::require_positive("c", c);
  detail::require_nonnegative("J1", J1);
  detail::require_positive("g", g);
  require(std::abs(l2 - (l1 + c)) <= 1e-12 * l2, "l2", l2,
          "equal to l1 + c = " + format_exact(l1 + c) + " (arc centre, leg centre of mass and hip on the leg axis)");
  require(r < leg_length(), "r", r, "below the leg length l = l2 + r");
}

ArcFootBiped::ArcFootBiped(const ArcFootParameters& p, std::string name) : p_(p), name_(std::move(name)) {
  p_.validate();
  q_ = make_constants<double>(p_, [](const char*, double v) { return v; });
}

std::vector<std::string> ArcFootBiped::parameter_names() const { return {"m1", "m2", "r", "l1", "l2", "c", "J1", "g"}; }

ArcFootBiped::LiftedConstants ArcFootBiped::lifted_constants(const ParameterDirection& d) const {
  d.check_names(parameter_names(), name_);
  using D = model_detail::Dual<1>;
  return make_constants<D>(p_, [&d](const char* name, double v) {
    D x(v, 1, 0);
    x.derivatives()[0] = 0.0;
    for (const auto& [n, w] : d.weights)
      if (n == name) x.derivatives()[0] = w;
    return x;
  });
}

std::shared_ptr<const WalkerModel> ArcFootBiped::moved_along(const ParameterDirection& d, double t) const {
  d.check_names(parameter_names(), name_);
  ArcFootParameters p = p_;
  double* field[] = {&p.m1, &p.m2, &p.r, &p.l1, &p.l2, &p.c, &p.J1, &p.g};
  const auto names = parameter_names();
  for (const auto& [n, w] : d.weights)
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) *field[i] += w * t;
  return std::make_shared<ArcFootBiped>(p, name_);  // validates: names the parameter that left its range
}

StateVector ArcFootBiped::dynamics_parameter_derivative(const StateVector& x, double u, double slope,
                                                        const ParameterDirection& d) const {
  StateVector fp(4);
  rhs_parameter_derivative(lifted_constants(d), x, u, std::sin(slope), std::cos(slope), fp);
  return fp;
}

StateVector ArcFootBiped::impact_parameter_derivative(const StateVector& pre, const ParameterDirection& d) const {
  using D = model_detail::Dual<1>;
  Eigen::Matrix<D, 4, 1> xd, yd;
  for (int i = 0; i < 4; ++i) xd[i] = D(pre[i]);
  impact_q(lifted_constants(d), xd, yd);
  StateVector dp(4);
  for (int i = 0; i < 4; ++i) dp[i] = yd[i].derivatives()[0];
  return dp;
}

// The guard (theta1 + theta2) and the section (theta2 = -theta1) hold no parameter.
StateVector ArcFootBiped::section_to_state_parameter_derivative(const StateVector&, double,
                                                                const ParameterDirection& d) const {
  d.check_names(parameter_names(), name_);
  return StateVector::Zero(4);
}
double ArcFootBiped::heel_strike_guard_parameter_derivative(const StateVector&, const ParameterDirection& d) const {
  d.check_names(parameter_names(), name_);
  return 0.0;
}

Eigen::Matrix2d ArcFootBiped::mass_matrix(double theta1, double theta2) const {
  Eigen::Matrix2d M;
  M(0, 0) = q_.a0 + q_.a1 * std::cos(theta1);
  M(0, 1) = M(1, 0) = -q_.m1c * (p_.r * std::cos(theta2) + p_.l2 * std::cos(theta1 - theta2));
  M(1, 1) = q_.m22;
  return M;
}

std::vector<std::string> ArcFootBiped::state_names() const {
  return {"theta1", "theta2", "dtheta1", "dtheta2"};
}
std::vector<std::string> ArcFootBiped::section_names() const { return {"theta1", "dtheta1", "dtheta2"}; }

std::optional<std::string> ArcFootBiped::invalid_start(const StateVector& s, double) const {
  if (s.size() != 3) return "the " + name_ + " section state has 3 values (theta1, dtheta1, dtheta2), got " + std::to_string(s.size());
  if (!s.allFinite()) return std::string("section state values must be finite");
  if (!(s[0] > 0.0 && s[0] < std::numbers::pi / 2))
    return "theta1 = " + format_exact(s[0]) +
           ": a step starts with the stance leg leaning back, 0 < theta1 < pi/2 (otherwise the swing "
           "foot starts in front of the stance foot and moves below the ground)";
  return std::nullopt;
}

ImpactResult ArcFootBiped::impact(const StateVector& pre, const StateVector& step_start, double) const {
  ImpactResult res;
  res.post.resize(4);
  impact_t(pre, res.post);
  const double a = pre[0], b = pre[1];
  res.step_length = p_.r * (step_start[0] - a) - p_.l2 * std::sin(a) + p_.l2 * std::sin(b);
  res.energy_loss = kinetic_energy(pre) - kinetic_energy(res.post);
  return res;
}

double ArcFootBiped::kinetic_energy(const StateVector& x) const {
  const Eigen::Vector2d w(x[2], x[3]);
  return 0.5 * w.dot(mass_matrix(x[0], x[1]) * w);
}

SlopePoint ArcFootBiped::hip_position(const StateVector& x, const StateVector& step_start) const {
  return {-p_.r * (x[0] - step_start[0]) - p_.l2 * std::sin(x[0]), p_.r + p_.l2 * std::cos(x[0])};
}

double ArcFootBiped::default_t_max() const {
  return 5.0 * 2.0 * std::numbers::pi * std::sqrt(p_.leg_length() / p_.g);  // five pendulum periods
}

SectionBox ArcFootBiped::plausible_section_box(double) const {
  // Half inter-leg angles up to ~34 degrees; rates up to a few times sqrt(g/l).
  const double w = std::sqrt(p_.g / p_.leg_length());
  SectionBox b{StateVector(3), StateVector(3)};
  b.lo << 0.02, -1.5 * w, -1.5 * w;
  b.hi << 0.6, -0.01 * w, 1.5 * w;
  return b;
}

nlohmann::json ArcFootBiped::parameters_json() const {
  return {{"m1", p_.m1}, {"m2", p_.m2}, {"r", p_.r}, {"l1", p_.l1}, {"l2", p_.l2},
          {"c", p_.c},   {"J1", p_.J1}, {"g", p_.g}, {"l", p_.leg_length()}};
}

}  // namespace saunter
