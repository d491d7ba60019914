#pragma once
/// The seed's quasi-passive biped: two identical rigid legs with circular arc feet rolling on the
/// slope, a hip point mass and a hip actuator. With r = 0 and J1 = 0 it is the point-foot compass
/// gait of Goswami, Thuilot and Espiau. Equations: docs/model.md.
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "saunter/model/slope_trig.hpp"
#include "saunter/model/walker_model.hpp"

namespace saunter {

/// Parameters (Table 1 of the seed for the defaults). Lengths [m], masses [kg], inertia [kg m^2].
struct ArcFootParameters {
  double m1 = 1.0;   ///< leg mass (at the leg centre of mass)
  double m2 = 2.0;   ///< hip point mass
  double r = 0.3;    ///< foot arc radius
  double l1 = 0.55;  ///< leg centre of mass to arc centre
  double l2 = 0.7;   ///< hip to arc centre
  double c = 0.15;   ///< hip to leg centre of mass
  double J1 = 0.01;  ///< leg inertia about its centre of mass
  double g = 9.8;    ///< gravity [m/s^2]

  double leg_length() const { return l2 + r; }
  /// Throws std::invalid_argument naming the offending field and the allowed range.
  void validate() const;
  /// The seed's Table 1 walker.
  static ArcFootParameters seed_table1() { return {}; }
  /// The point-foot compass gait (Goswami et al.): leg mass 5 at 0.5 from the foot, hip mass 10.
  static ArcFootParameters compass_gait() { return {5.0, 10.0, 0.0, 0.5, 1.0, 0.5, 0.0, 9.81}; }
};

/// Full state (theta1, theta2, dtheta1, dtheta2): angles from the slope normal, counter-clockwise
/// positive, walking towards +x (downhill); theta1 the stance leg. Section (theta1, dtheta1, dtheta2)
/// just after heel strike, theta2 = -theta1 implied.
class ArcFootBiped final : public WalkerModel {
 public:
  static constexpr int kStateDim = 4;

  /// `name` distinguishes the parameter sets on the command line ("arc-foot", "compass-gait").
  explicit ArcFootBiped(const ArcFootParameters& p, std::string name = "arc-foot");
  const ArcFootParameters& parameters() const { return p_; }

  // Fixed-size kernels used by the fast integrator (and by the virtual interface below).
  template <class X, class DX>
  void rhs(const X& x, double u, const SlopeTrig& sl, DX& dxdt) const {
    const double s1 = std::sin(x[0]), c1 = std::cos(x[0]);
    const double s2 = std::sin(x[1]), c2 = std::cos(x[1]);
    const double s12 = s1 * c2 - c1 * s2, c12 = c1 * c2 + s1 * s2;
    const double w1 = x[2], w2 = x[3];
    const double M11 = a0_ + a1_ * c1;
    const double M12 = -m1c_ * (p_.r * c2 + p_.l2 * c12);
    const double M22 = m22_;
    const double sin1 = s1 * sl.c - c1 * sl.s;  // sin(theta1 - phi)
    const double sin2 = s2 * sl.c - c2 * sl.s;  // sin(theta2 - phi)
    const double h1 = -p_.r * s1 * K_ * w1 * w1 + m1c_ * (p_.r * s2 - p_.l2 * s12) * w2 * w2 +
                      p_.g * (roll_ * sl.s - K_ * sin1);
    const double h2 = m1c_ * p_.l2 * s12 * w1 * w1 + p_.g * m1c_ * sin2;
    const double b1 = -u - h1, b2 = u - h2;
    const double inv_det = 1.0 / (M11 * M22 - M12 * M12);
    dxdt[0] = w1;
    dxdt[1] = w2;
    dxdt[2] = (M22 * b1 - M12 * b2) * inv_det;
    dxdt[3] = (M11 * b2 - M12 * b1) * inv_det;
  }
  template <class X> double guard_t(const X& x) const { return x[0] + x[1]; }
  template <class X> double backward_t(const X& x) const { return x[2]; }
  template <class X> double hip_height_t(const X& x) const { return p_.r + p_.l2 * std::cos(x[0]); }
  template <class X> double hip_rate_t(const X& x) const { return x[3] - x[2]; }

  /// Mass matrix M(q) of the swing phase (2x2).
  Eigen::Matrix2d mass_matrix(double theta1, double theta2) const;

  std::string name() const override { return name_; }
  int state_dim() const override { return kStateDim; }
  int section_dim() const override { return 3; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> section_names() const override;
  bool has_actuator() const override { return true; }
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
  double default_t_max() const override;
  double default_min_hip_height() const override { return 0.5 * p_.leg_length(); }
  nlohmann::json parameters_json() const override;
  std::unique_ptr<SwingIntegrator> make_fast_integrator(const IntegratorOptions& opt) const override;

 private:
  ArcFootParameters p_;
  std::string name_;
  // Constant parts of the equations of motion (docs/model.md, section "Swing phase").
  double K_ = 0, a0_ = 0, a1_ = 0, m1c_ = 0, m22_ = 0, roll_ = 0;
};

}  // namespace saunter
