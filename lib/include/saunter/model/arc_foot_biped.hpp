#pragma once
/// The seed's quasi-passive biped: two identical rigid legs with circular arc feet rolling on the
/// slope, a hip point mass and a hip actuator. With r = 0 and J1 = 0 it is the point-foot compass
/// gait of Goswami, Thuilot and Espiau. Equations: docs/model.md.
#include <cmath>
#include <string>

#include <Eigen/Core>

#include "saunter/model/sincos_pair.hpp"
#include "saunter/model/walker_model_kernels.hpp"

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
class ArcFootBiped final : public WalkerModelKernels<ArcFootBiped, 4, 3> {
 public:
  /// `name` distinguishes the parameter sets on the command line ("arc-foot", "compass-gait").
  explicit ArcFootBiped(const ArcFootParameters& p, std::string name = "arc-foot");
  const ArcFootParameters& parameters() const { return p_; }

  /// The parameters and the constant parts of the equations of motion (docs/model.md, section
  /// "Swing phase") in scalar type P: double for the model's own kernels, a dual number whose
  /// derivative is the rate along a ParameterDirection for the parameter derivatives.
  template <class P>
  struct Constants {
    P m1, m2, r, l1, l2, c, J1, g;
    P K, a0, a1, m1c, m22, roll;
  };
  /// The constants of parameters p, each lifted by `lift(name, value)` to P.
  template <class P, class Lift>
  static Constants<P> make_constants(const ArcFootParameters& p, const Lift& lift);
  /// The constants as dual numbers whose derivative is the rate along d (d's names checked).
  using LiftedConstants = Constants<model_detail::Dual<1>>;
  LiftedConstants lifted_constants(const ParameterDirection& d) const;

  // Scalar-generic kernels (T = double, or a dual number for the Jacobians).
  template <class X, class T, class DX>
  void rhs(const X& x, const T& u, const T& ss, const T& cs, DX& dxdt) const {
    rhs_q(q_, x, u, ss, cs, dxdt);
  }
  /// The vector field with the constants q (rhs() is rhs_q(constants of the model)).
  template <class P, class X, class T, class DX>
  static void rhs_q(const Constants<P>& q, const X& x, const T& u, const T& ss, const T& cs, DX& dxdt) {
    T s1, c1, s2, c2;
    sincos_pair(T(x[0]), T(x[1]), s1, c1, s2, c2);
    const T s12 = s1 * c2 - c1 * s2, c12 = c1 * c2 + s1 * s2;
    const T w1 = x[2], w2 = x[3];
    const T M11 = q.a0 + q.a1 * c1;
    const T M12 = -q.m1c * (q.r * c2 + q.l2 * c12);
    const P& M22 = q.m22;
    const T sin1 = s1 * cs - c1 * ss;  // sin(theta1 - phi)
    const T sin2 = s2 * cs - c2 * ss;  // sin(theta2 - phi)
    const T h1 = -q.r * q.K * s1 * w1 * w1 + q.m1c * (q.r * s2 - q.l2 * s12) * w2 * w2 +
                 q.g * (q.roll * ss - q.K * sin1);
    const T h2 = q.m1c * q.l2 * s12 * w1 * w1 + q.g * q.m1c * sin2;
    const T b1 = -u - h1, b2 = u - h2;
    const T inv_det = 1.0 / (M11 * M22 - M12 * M12);
    dxdt[0] = w1;
    dxdt[1] = w2;
    dxdt[2] = (M22 * b1 - M12 * b2) * inv_det;
    dxdt[3] = (M11 * b2 - M12 * b1) * inv_det;
  }
  /// d(rhs)/dt along the direction of `q` (lifted_constants()) at fixed x, u and slope.
  template <class X, class FP>
  static void rhs_parameter_derivative(const LiftedConstants& q, const X& x, double u, double ss, double cs, FP& fp) {
    using D = model_detail::Dual<1>;
    Eigen::Matrix<D, 4, 1> xd, fd;
    for (int i = 0; i < 4; ++i) xd[i] = D(x[i]);
    rhs_q(q, xd, D(u), D(ss), D(cs), fd);
    for (int i = 0; i < 4; ++i) fp[i] = fd[i].derivatives()[0];
  }
  template <class X> typename X::Scalar guard_t(const X& x) const { return x[0] + x[1]; }
  template <class X> typename X::Scalar backward_t(const X& x) const { return x[2]; }
  template <class X> typename X::Scalar hip_height_t(const X& x) const {
    using std::cos;
    return p_.r + p_.l2 * cos(x[0]);
  }
  template <class X> typename X::Scalar hip_rate_t(const X& x) const { return x[3] - x[2]; }
  template <class S, class X> void section_to_state_t(const S& s, double, X& x) const {
    x[0] = s[0], x[1] = -s[0], x[2] = s[1], x[3] = s[2];
  }
  template <class X, class S> void state_to_section_t(const X& x, S& s) const { s[0] = x[0], s[1] = x[2], s[2] = x[3]; }
  /// Total mechanical energy; the potential is measured from the point of the slope below the
  /// stance arc centre at theta1 = 0, which is fixed during a step.
  template <class X> typename X::Scalar energy_t(const X& x, double ss, double cs) const {
    using std::cos, std::sin;
    using T = typename X::Scalar;
    const T t1 = x[0], t2 = x[1], s1 = sin(t1), c1 = cos(t1), s2 = sin(t2), c2 = cos(t2);
    const T M11 = q_.a0 + q_.a1 * c1, M12 = -q_.m1c * (p_.r * c2 + p_.l2 * cos(t1 - t2));
    const T kinetic = 0.5 * (M11 * x[2] * x[2] + 2.0 * M12 * x[2] * x[3] + q_.m22 * x[3] * x[3]);
    const double m1 = p_.m1, m2 = p_.m2, r = p_.r, l1 = p_.l1, l2 = p_.l2, c = p_.c;
    // Heights along gravity of the stance centre of mass, the hip and the swing centre of mass.
    const T V = p_.g * (m1 * ((r * t1 + l1 * s1) * ss + (r + l1 * c1) * cs) + m2 * ((r * t1 + l2 * s1) * ss + (r + l2 * c1) * cs) +
                        m1 * ((r * t1 + l2 * s1 - c * s2) * ss + (r + l2 * c1 - c * c2) * cs));
    return kinetic + V;
  }
  /// Post-impact state (legs swapped) from angular momentum balances (docs/model.md).
  template <class Pre, class Post> void impact_t(const Pre& pre, Post& post) const { impact_q(q_, pre, post); }
  /// The impact map with the constants q.
  template <class Q, class Pre, class Post> static void impact_q(const Constants<Q>& q, const Pre& pre, Post& post);

  /// Mass matrix M(q) of the swing phase (2x2).
  Eigen::Matrix2d mass_matrix(double theta1, double theta2) const;

  std::string name() const override { return name_; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> section_names() const override;
  bool has_actuator() const override { return true; }
  std::optional<std::string> invalid_start(const StateVector& s, double slope) const override;
  bool heel_strike_admissible(const StateVector& x) const override { return x[0] < 0.0; }
  bool backward_admissible(const StateVector& x, double slope) const override { return x[0] > slope; }
  ImpactResult impact(const StateVector& pre, const StateVector& step_start, double slope) const override;
  double kinetic_energy(const StateVector& x) const override;
  SlopePoint hip_position(const StateVector& x, const StateVector& step_start) const override;
  double default_t_max() const override;
  double default_min_hip_height() const override { return 0.5 * p_.leg_length(); }
  SectionBox plausible_section_box(double slope) const override;
  nlohmann::json parameters_json() const override;
  /// m1, m2, r, l1, l2, c, J1, g (a direction must keep l2 = l1 + c, e.g. "r,l2:-1,l1:-1").
  std::vector<std::string> parameter_names() const override;
  std::shared_ptr<const WalkerModel> moved_along(const ParameterDirection& d, double t) const override;
  StateVector dynamics_parameter_derivative(const StateVector& x, double u, double slope,
                                            const ParameterDirection& d) const override;
  StateVector impact_parameter_derivative(const StateVector& pre, const ParameterDirection& d) const override;
  StateVector section_to_state_parameter_derivative(const StateVector& s, double slope,
                                                    const ParameterDirection& d) const override;
  double heel_strike_guard_parameter_derivative(const StateVector& x, const ParameterDirection& d) const override;

 private:
  ArcFootParameters p_;
  std::string name_;
  Constants<double> q_;
};

template <class P, class Lift>
ArcFootBiped::Constants<P> ArcFootBiped::make_constants(const ArcFootParameters& p, const Lift& lift) {
  Constants<P> q;
  q.m1 = lift("m1", p.m1), q.m2 = lift("m2", p.m2), q.r = lift("r", p.r), q.l1 = lift("l1", p.l1);
  q.l2 = lift("l2", p.l2), q.c = lift("c", p.c), q.J1 = lift("J1", p.J1), q.g = lift("g", p.g);
  q.K = q.m1 * q.l1 + (q.m1 + q.m2) * q.l2;
  q.a0 = q.m1 * (q.r * q.r + q.l1 * q.l1) + q.J1 + (q.m1 + q.m2) * (q.r * q.r + q.l2 * q.l2);
  q.a1 = 2.0 * q.r * q.K;
  q.m1c = q.m1 * q.c;
  q.m22 = q.m1 * q.c * q.c + q.J1;
  q.roll = (2.0 * q.m1 + q.m2) * q.r;
  return q;
}

template <class Q, class Pre, class Post>
void ArcFootBiped::impact_q(const Constants<Q>& q, const Pre& pre, Post& post) {
  using std::cos, std::sin;
  using T = typename Pre::Scalar;
  struct V2 {
    T x, y;
  };
  auto add = [](const V2& a, const V2& b) { return V2{a.x + b.x, a.y + b.y}; };
  auto sub = [](const V2& a, const V2& b) { return V2{a.x - b.x, a.y - b.y}; };
  auto scale = [](const T& k, const V2& a) { return V2{k * a.x, k * a.y}; };
  auto cross = [](const V2& a, const V2& b) -> T { return a.x * b.y - a.y * b.x; };
  // Legs: A the old stance (angle a, new swing), B the old swing (angle b, new stance).
  const T a = pre[0], b = pre[1], da = pre[2], db = pre[3];
  const V2 axis_a{-sin(a), cos(a)}, axis_b{-sin(b), cos(b)};      // foot -> hip
  const V2 perp_a{cos(a), sin(a)}, perp_b{cos(b), sin(b)};        // -d(axis)/d(angle)
  const Q &m1 = q.m1, &m2 = q.m2, &r = q.r, &l1 = q.l1, &l2 = q.l2, &c = q.c, &J = q.J1;
  const V2 C1{T(0.0), T(r)};
  const V2 H = add(C1, scale(T(l2), axis_a));
  const V2 GA = add(C1, scale(T(l1), axis_a));
  const V2 GB = sub(H, scale(T(c), axis_b));
  const V2 P = sub(sub(H, scale(T(l2), axis_b)), V2{T(0.0), T(r)});  // new contact point
  const V2 roll{T(-r), T(0.0)};
  // Velocities per unit rate: before (old stance rolling), after (new stance rolling about P).
  const V2 uA = sub(roll, scale(T(l1), perp_a)), uH = sub(roll, scale(T(l2), perp_a)), uB = scale(T(c), perp_b);
  const V2 wB = sub(roll, scale(T(l1), perp_b)), wH = sub(roll, scale(T(l2), perp_b)), wA = scale(T(c), perp_a);
  const V2 GAP = sub(GA, P), GBP = sub(GB, P), HP = sub(H, P), GAH = sub(GA, H);
  // Whole walker about P, and the trailing leg A about the hip.
  const T pre_a = m1 * cross(GAP, uA) + J + m2 * cross(HP, uH) + m1 * cross(GBP, uH);
  const T pre_b = m1 * cross(GBP, uB) + J;
  const T q11 = m1 * cross(GBP, wB) + J + m2 * cross(HP, wH) + m1 * cross(GAP, wH);
  const T q12 = m1 * cross(GAP, wA) + J;
  const T q21 = m1 * cross(GAH, wH);
  const T q22 = J + m1 * cross(GAH, wA);
  const T r1 = pre_a * da + pre_b * db;
  const T r2 = (J + m1 * cross(GAH, uA)) * da;
  const T det = q11 * q22 - q12 * q21;
  post[0] = b;
  post[1] = a;
  post[2] = (q22 * r1 - q12 * r2) / det;  // new stance rate
  post[3] = (q11 * r2 - q21 * r1) / det;  // new swing rate
}

}  // namespace saunter
