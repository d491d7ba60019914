#pragma once
// The critical normal-form coefficient of a period doubling, the test function of a generalised
// period doubling (the PD's criticality changes where it crosses zero).
#include <functional>
#include <optional>

#include <Eigen/Core>

namespace saunter::analysis::detail {

/// On the centre manifold of a map x -> f(x) with one multiplier at -1, f is conjugate to
/// eta -> -eta + c eta^3 + O(eta^4), so f(f(eta)) = eta - 2 c eta^3: c > 0 attracts there (a
/// supercritical PD: a stable period-2 orbit is born on the side where the fixed point is unstable,
/// at amplitude eta^2 = beta / c for a multiplier -(1 + beta)), c < 0 repels (subcritical: the
/// period-2 orbit lies on the stable side and is unstable). Kuznetsov's formula:
///   c = <p, C(q,q,q)>/6 + <p, B(q, (I - J)^{-1} B(q,q))>/2,  J q = -q, J^T p = -p, <p, q> = 1,
/// with B and C the second and third derivatives of f. The sign of c does not depend on how q is
/// scaled (c scales with |q|^2); here |q| = 1, so eta is the displacement along the unit vector q
/// measured by p.
struct PdNormalForm {
  double c = 0.0;
  Eigen::VectorXd q, p;  ///< right (unit) and left (<p, q> = 1) eigenvectors for -1
};

/// The Jacobian of f at a point, or nothing where f is not defined there (the walker fell).
using JacobianAt = std::function<std::optional<Eigen::MatrixXd>(const Eigen::VectorXd&)>;

/// c at x, where f has the Jacobian J with a (real) multiplier near -1, from exact Jacobians at
/// x +- h q: B(q, v) = (J(x+hq) - J(x-hq)) v / 2h and C(q,q,q) = (J(x+hq) - 2 J + J(x-hq)) q / h^2,
/// both with O(h^2) error. Nothing if a Jacobian is missing, the multiplier nearest -1 is complex,
/// or I - J (a multiplier at +1: fold-flip) or <p, q> (a double -1: resonance 1:2) is singular.
std::optional<PdNormalForm> pd_normal_form(const Eigen::MatrixXd& J, const Eigen::VectorXd& x, const JacobianAt& jacobian_at,
                                           double h);

}  // namespace saunter::analysis::detail
