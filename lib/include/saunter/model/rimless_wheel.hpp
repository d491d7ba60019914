#pragma once
/// The rimless wheel: a point mass on massless spokes of length l, 2*alpha between spokes. Its
/// fixed point and multiplier are analytic, a cheap check that the analysis is generic in the
/// section dimension (here 1).
#include <cmath>

#include "saunter/model/slope_trig.hpp"
#include "saunter/model/walker_model.hpp"

namespace saunter {

struct RimlessWheelParameters {
  double l = 1.0;                     ///< spoke length [m]
  double alpha = 0.39269908169872414; ///< half inter-spoke angle [rad] (pi/8: 8 spokes)
  double g = 9.81;                    ///< gravity [m/s^2]
  void validate() const;
};

/// Full state (theta, dtheta): stance spoke angle from the slope normal (counter-clockwise, so
/// rolling downhill decreases it) and its rate. Section: omega = -dtheta just after impact (the
/// forward rolling rate, positive downhill).
class RimlessWheel final : public WalkerModel {
 public:
  static constexpr int kStateDim = 2;

  explicit RimlessWheel(const RimlessWheelParameters& p);
  const RimlessWheelParameters& parameters() const { return p_; }

  template <class X, class DX>
  void rhs(const X& x, double /*u*/, const SlopeTrig& sl, DX& dxdt) const {
    dxdt[0] = x[1];
    dxdt[1] = g_over_l_ * (std::sin(x[0]) * sl.c - std::cos(x[0]) * sl.s);  // sin(theta - slope)
  }
  template <class X> double guard_t(const X& x) const { return x[0] + p_.alpha; }
  template <class X> double backward_t(const X& x) const { return x[1]; }
  template <class X> double hip_height_t(const X& x) const { return p_.l * std::cos(x[0]); }
  template <class X> double hip_rate_t(const X&) const { return 0.0; }

  /// Analytic post-impact rolling rate of the steady gait, cot(2a) sqrt(4 (g/l) sin(a) sin(slope)).
  double analytic_omega(double slope) const;
  /// Analytic multiplier of the step map, cos^2(2 alpha).
  double analytic_multiplier() const;

  std::string name() const override { return "rimless"; }
  int state_dim() const override { return kStateDim; }
  int section_dim() const override { return 1; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> section_names() const override;
  bool has_actuator() const override { return false; }
  StateVector section_to_state(const StateVector& s, double slope) const override;
  StateVector state_to_section(const StateVector& x) const override;
  std::optional<std::string> invalid_start(const StateVector& s, double slope) const override;
  void dynamics(const StateVector& x, double u, double slope, StateVector& dxdt) const override;
  double heel_strike_guard(const StateVector& x) const override { return guard_t(x); }
  bool heel_strike_admissible(const StateVector&) const override { return true; }
  double backward_guard(const StateVector& x) const override { return backward_t(x); }
  bool backward_admissible(const StateVector& x, double slope) const override { return x[0] > slope; }
  double hip_height(const StateVector& x) const override { return hip_height_t(x); }
  double hip_rate(const StateVector& x) const override { return hip_rate_t(x); }
  ImpactResult impact(const StateVector& pre, const StateVector& step_start, double slope) const override;
  double kinetic_energy(const StateVector& x) const override;
  double energy(const StateVector& x, double slope) const override;
  SlopePoint hip_position(const StateVector& x, const StateVector& step_start) const override;
  double default_t_max() const override { return 20.0; }
  double default_min_hip_height() const override { return 0.0; }
  nlohmann::json parameters_json() const override;
  std::unique_ptr<SwingIntegrator> make_fast_integrator(const IntegratorOptions& opt) const override;

 private:
  RimlessWheelParameters p_;
  double g_over_l_ = 0;
};

}  // namespace saunter
