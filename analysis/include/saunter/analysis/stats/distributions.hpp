#pragma once
/// The distribution functions the tests and the power analysis need: the standard normal and
/// Student's t. The t CDF is the regularized incomplete beta function of
/// first_passage_estimate.hpp (Lentz's continued fraction), I_{v/(v+t^2)}(v/2, 1/2).

namespace saunter::analysis::stats {

/// Phi(x), the standard normal CDF.
double normal_cdf(double x);
/// Phi^{-1}(p) for p in (0, 1) (Acklam's rational approximation, polished by one Halley step on
/// erfc: about 1e-15 relative). std::invalid_argument outside (0, 1).
double normal_quantile(double p);
/// P(T <= t) for Student's t with `df` > 0 degrees of freedom (df may be fractional, as Welch's is).
double student_t_cdf(double t, double df);
/// P(|T| >= |t|), the two-sided tail, computed directly (no 1 - cdf cancellation for small p).
double student_t_two_sided(double t, double df);
/// The p-quantile of Student's t (bisection on student_t_cdf to double precision).
double student_t_quantile(double p, double df);

}  // namespace saunter::analysis::stats
