#pragma once
/// Garcia, Chatterjee, Ruina and Coleman's simplest walking model (1998): point-mass hip, massless
/// legs with infinitesimal point feet, scaled so that g = l = 1. The slope is its only parameter.
/// Written in the absolute leg angles of the other bipeds: theta1 = Garcia's theta, theta2 =
/// theta - phi (phi the angle between the legs).
#include <cmath>

#include "saunter/model/slope_trig.hpp"
#include "saunter/model/walker_model.hpp"

namespace saunter {

/// Full state (theta1, theta2, dtheta1, dtheta2); section (theta, dtheta) just after heel strike.
class SimplestWalker final : public WalkerModel {
 public:
  static constexpr int kStateDim = 4;

  template <class X, class DX>
  void rhs(const X& x, double /*u*/, const SlopeTrig& sl, DX& dxdt) const {
    const double s1 = std::sin(x[0]), c1 = std::cos(x[0]);
    const double sphi = std::sin(x[0] - x[1]);
    dxdt[0] = x[2];
    dxdt[1] = x[3];
    dxdt[2] = s1 * sl.c - c1 * sl.s;                         // sin(theta1 - slope)
    dxdt[3] = sphi * (c1 * sl.c + s1 * sl.s - x[2] * x[2]);  // cos(theta1 - slope) - dtheta1^2
  }
  template <class X> double guard_t(const X& x) const { return x[0] + x[1]; }
  template <class X> double backward_t(const X& x) const { return x[2]; }
  template <class X> double hip_height_t(const X& x) const { return std::cos(x[0]); }
  template <class X> double hip_rate_t(const X& x) const { return x[3] - x[2]; }

  std::string name() const override { return "simplest"; }
  int state_dim() const override { return kStateDim; }
  int section_dim() const override { return 2; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> section_names() const override;
  bool has_actuator() const override { return false; }
  StateVector section_to_state(const StateVector& s, double slope) const override;
  StateVector state_to_section(const StateVector& x) const override;
  std::optional<std::string> invalid_start(const StateVector& s, double slope) const override;
  void dynamics(const StateVector& x, double u, double slope, StateVector& dxdt) const override;
  double heel_strike_guard(const StateVector& x) const override { return guard_t(x); }
  bool heel_strike_admissible(const StateVector& x) const override { return x[0] < 0.0; }
  double backward_guard(const StateVector& x) const override { return backward_t(x); }
  bool backward_admissible(const StateVector& x, double slope) const override { return x[0] > slope; }
  double hip_height(const StateVector& x) const override { return hip_height_t(x); }
  double hip_rate(const StateVector& x) const override { return hip_rate_t(x); }
  ImpactResult impact(const StateVector& pre, const StateVector& step_start, double slope) const override;
  double kinetic_energy(const StateVector& x) const override;
  double energy(const StateVector& x, double slope) const override;
  SlopePoint hip_position(const StateVector& x, const StateVector& step_start) const override;
  double default_t_max() const override { return 20.0; }
  double default_min_hip_height() const override { return 0.5; }
  nlohmann::json parameters_json() const override;
  std::unique_ptr<SwingIntegrator> make_fast_integrator(const IntegratorOptions& opt) const override;
};

}  // namespace saunter
