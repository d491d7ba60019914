#include "saunter/analysis/first_passage_estimate.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace saunter::analysis {

namespace {

// Continued fraction of I_x(a, b) by the modified Lentz method (Numerical Recipes 6.4), for
// x < (a + 1) / (a + b + 2), where it converges in O(sqrt(max(a, b x))) terms.
double beta_fraction(double a, double b, double x) {
  constexpr double tiny = 1e-300, eps = 1e-16;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (long m = 1; m <= 10000000; ++m) {
    const double m2 = 2.0 * static_cast<double>(m), md = static_cast<double>(m);
    double aa = md * (b - md) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + md) * (qab + md) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < eps) return h;
  }
  return h;  // not reached for the counts of walks (m grows like sqrt(F))
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0 && x <= 1.0))
    throw std::invalid_argument("regularized_incomplete_beta: needs a, b > 0 and x in [0, 1]");
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double lbt = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(lbt) * beta_fraction(a, b, x) / a;
  return 1.0 - std::exp(lbt) * beta_fraction(b, a, 1.0 - x) / b;
}

double beta_quantile(double a, double b, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw std::invalid_argument("beta_quantile: q must be in [0, 1]");
  double lo = 0.0, hi = 1.0;
  // 1100 halvings reach the smallest doubles; stop once the interval no longer shrinks.
  for (int i = 0; i < 1100; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (regularized_incomplete_beta(a, b, mid) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

FirstPassageEstimate estimate_first_passage(long falls, double exposure, double confidence) {
  if (falls < 0 || !(exposure >= 0.0) || static_cast<double>(falls) > exposure || !std::isfinite(exposure))
    throw std::invalid_argument("estimate_first_passage: needs 0 <= falls <= exposure (steps), got " +
                                std::to_string(falls) + " falls in " + std::to_string(exposure) + " steps");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("estimate_first_passage: confidence must be in (0, 1), got " + std::to_string(confidence));
  constexpr double inf = std::numeric_limits<double>::infinity();
  FirstPassageEstimate e;
  e.falls = falls;
  e.exposure = exposure;
  e.confidence = confidence;
  if (exposure == 0.0) return e;  // nothing walked: nothing known
  const double f = static_cast<double>(falls), alpha = 1.0 - confidence;
  e.fall_rate = f / exposure;
  e.mfpt = falls == 0 ? inf : exposure / f;
  e.rate_lo = falls == 0 ? 0.0 : beta_quantile(f, exposure - f + 1.0, alpha / 2.0);
  e.rate_hi = f == exposure ? 1.0 : beta_quantile(f + 1.0, exposure - f, 1.0 - alpha / 2.0);
  e.mfpt_lo = 1.0 / e.rate_hi;
  e.mfpt_hi = falls == 0 ? inf : 1.0 / e.rate_lo;
  return e;
}

FirstPassageEstimate estimate_first_passage(const std::vector<WalkOutcome>& walks, double confidence) {
  long falls = 0;
  double exposure = 0.0;
  for (const WalkOutcome& w : walks) {
    if (w.steps < 0 || (w.fell && w.steps < 1))
      throw std::invalid_argument("estimate_first_passage: a walk has " + std::to_string(w.steps) +
                                  " steps (a fall counts its own step, so a walk that fell has at least 1)");
    falls += w.fell ? 1 : 0;
    exposure += static_cast<double>(w.steps);
  }
  FirstPassageEstimate e = estimate_first_passage(falls, exposure, confidence);
  e.walks = static_cast<long>(walks.size());
  return e;
}

}  // namespace saunter::analysis
