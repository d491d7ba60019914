#pragma once
/// Garcia, Chatterjee, Ruina and Coleman's simplest walking model (1998): point-mass hip, massless
/// legs with infinitesimal point feet, scaled so that g = l = 1. The slope is its only parameter.
/// Written in the absolute leg angles of the other bipeds: theta1 = Garcia's theta, theta2 =
/// theta - phi (phi the angle between the legs).
#include <cmath>

#include "saunter/model/walker_model_kernels.hpp"

namespace saunter {

/// Full state (theta1, theta2, dtheta1, dtheta2); section (theta, dtheta) just after heel strike.
class SimplestWalker final : public WalkerModelKernels<SimplestWalker, 4, 2> {
 public:
  template <class X, class T, class DX>
  void rhs(const X& x, const T& /*u*/, const T& ss, const T& cs, DX& dxdt) const {
    using std::cos, std::sin;
    const T s1 = sin(x[0]), c1 = cos(x[0]);
    const T sphi = sin(x[0] - x[1]);
    dxdt[0] = x[2];
    dxdt[1] = x[3];
    dxdt[2] = s1 * cs - c1 * ss;                       // sin(theta1 - slope)
    dxdt[3] = sphi * (c1 * cs + s1 * ss - x[2] * x[2]);  // cos(theta1 - slope) - dtheta1^2
  }
  template <class X> typename X::Scalar guard_t(const X& x) const { return x[0] + x[1]; }
  template <class X> typename X::Scalar backward_t(const X& x) const { return x[2]; }
  template <class X> typename X::Scalar hip_height_t(const X& x) const {
    using std::cos;
    return cos(x[0]);
  }
  template <class X> typename X::Scalar hip_rate_t(const X& x) const { return x[3] - x[2]; }
  /// Garcia's post-impact swing rate: dphi = (1 - cos 2 theta) dtheta, so dtheta2 = cos(2 theta) dtheta.
  template <class S, class X> void section_to_state_t(const S& s, double, X& x) const {
    using std::cos;
    x[0] = s[0], x[1] = -s[0], x[2] = s[1], x[3] = cos(2.0 * s[0]) * s[1];
  }
  template <class X, class S> void state_to_section_t(const X& x, S& s) const { s[0] = x[0], s[1] = x[2]; }
  /// Energy per unit hip mass (scaled): dtheta1^2 / 2 + cos(theta1 - slope).
  template <class X> typename X::Scalar energy_t(const X& x, double ss, double cs) const {
    using std::cos, std::sin;
    return 0.5 * x[2] * x[2] + cos(x[0]) * cs + sin(x[0]) * ss;
  }
  /// Garcia et al. (1998) eq. 4 with the legs swapped: only the hip mass carries momentum.
  template <class P, class Q> void impact_t(const P& pre, Q& post) const {
    using std::cos;
    const typename P::Scalar c2 = cos(pre[0] - pre[1]);  // cos(2 theta^-) on the guard
    post[0] = pre[1], post[1] = pre[0], post[2] = c2 * pre[2], post[3] = c2 * c2 * pre[2];
  }

  std::string name() const override { return "simplest"; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> section_names() const override;
  bool has_actuator() const override { return false; }
  std::optional<std::string> invalid_start(const StateVector& s, double slope) const override;
  bool heel_strike_admissible(const StateVector& x) const override { return x[0] < 0.0; }
  bool backward_admissible(const StateVector& x, double slope) const override { return x[0] > slope; }
  ImpactResult impact(const StateVector& pre, const StateVector& step_start, double slope) const override;
  double kinetic_energy(const StateVector& x) const override;
  SlopePoint hip_position(const StateVector& x, const StateVector& step_start) const override;
  double default_t_max() const override { return 20.0; }
  double default_min_hip_height() const override { return 0.5; }
  SectionBox plausible_section_box(double slope) const override;
  nlohmann::json parameters_json() const override;
};

}  // namespace saunter
