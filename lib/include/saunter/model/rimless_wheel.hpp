#pragma once
/// The rimless wheel: a point mass on massless spokes of length l, 2*alpha between spokes. Its
/// fixed point and multiplier are analytic, a cheap check that the analysis is generic in the
/// section dimension (here 1).
#include <cmath>

#include "saunter/model/walker_model_kernels.hpp"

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
class RimlessWheel final : public WalkerModelKernels<RimlessWheel, 2, 1> {
 public:
  explicit RimlessWheel(const RimlessWheelParameters& p);
  const RimlessWheelParameters& parameters() const { return p_; }

  template <class X, class T, class DX>
  void rhs(const X& x, const T& /*u*/, const T& ss, const T& cs, DX& dxdt) const {
    using std::cos, std::sin;
    dxdt[0] = x[1];
    dxdt[1] = g_over_l_ * (sin(x[0]) * cs - cos(x[0]) * ss);  // sin(theta - slope)
  }
  template <class X> typename X::Scalar guard_t(const X& x) const { return x[0] + p_.alpha; }
  template <class X> typename X::Scalar backward_t(const X& x) const { return x[1]; }
  template <class X> typename X::Scalar hip_height_t(const X& x) const {
    using std::cos;
    return p_.l * cos(x[0]);
  }
  template <class X> typename X::Scalar hip_rate_t(const X&) const { return 0.0; }
  template <class S, class X> void section_to_state_t(const S& s, double, X& x) const { x[0] = p_.alpha, x[1] = -s[0]; }
  template <class X, class S> void state_to_section_t(const X& x, S& s) const { s[0] = -x[1]; }
  /// Angular momentum about the new contact: l^2 dtheta+ = l^2 cos(2 alpha) dtheta-.
  template <class P, class Q> void impact_t(const P& pre, Q& post) const {
    post[0] = pre[0] + 2.0 * p_.alpha, post[1] = std::cos(2.0 * p_.alpha) * pre[1];
  }

  /// Energy of the unit hub mass: l^2 dtheta^2 / 2 + g l cos(theta - slope).
  template <class X> typename X::Scalar energy_t(const X& x, double ss, double cs) const {
    using std::cos, std::sin;
    return 0.5 * p_.l * p_.l * x[1] * x[1] + p_.g * p_.l * (cos(x[0]) * cs + sin(x[0]) * ss);
  }
  /// Analytic post-impact rolling rate of the steady gait, cot(2a) sqrt(4 (g/l) sin(a) sin(slope)).
  double analytic_omega(double slope) const;
  /// Analytic multiplier of the step map, cos^2(2 alpha).
  double analytic_multiplier() const;

  std::string name() const override { return "rimless"; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> section_names() const override;
  bool has_actuator() const override { return false; }
  std::optional<std::string> invalid_start(const StateVector& s, double slope) const override;
  bool heel_strike_admissible(const StateVector&) const override { return true; }
  bool backward_admissible(const StateVector& x, double slope) const override { return x[0] > slope; }
  ImpactResult impact(const StateVector& pre, const StateVector& step_start, double slope) const override;
  double kinetic_energy(const StateVector& x) const override;
  SlopePoint hip_position(const StateVector& x, const StateVector& step_start) const override;
  double default_t_max() const override { return 20.0; }
  double default_min_hip_height() const override { return 0.0; }
  SectionBox plausible_section_box(double slope) const override;
  nlohmann::json parameters_json() const override;

 private:
  RimlessWheelParameters p_;
  double g_over_l_ = 0;
};

}  // namespace saunter
