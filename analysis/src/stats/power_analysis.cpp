#include "saunter/analysis/stats/power_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "saunter/analysis/stats/distributions.hpp"

namespace saunter::analysis::stats {
namespace {

void check_levels(double alpha, double power) {
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("power analysis: alpha must be in (0, 1)");
  if (!(power > 0.0 && power < 1.0)) throw std::invalid_argument("power analysis: power must be in (0, 1)");
}

}  // namespace

double seeds_for_difference_normal(double difference, double sd_x, double sd_y, double alpha, double power) {
  check_levels(alpha, power);
  if (!std::isfinite(difference) || !(sd_x >= 0.0) || !(sd_y >= 0.0) || !std::isfinite(sd_x + sd_y))
    throw std::invalid_argument("power analysis: needs a finite difference and finite sds >= 0");
  if (difference == 0.0) return INFINITY;
  const double z = normal_quantile(1.0 - 0.5 * alpha) + normal_quantile(power);
  return z * z * (sd_x * sd_x + sd_y * sd_y) / (difference * difference);
}

double seeds_for_difference(double difference, double sd_x, double sd_y, double alpha, double power) {
  const double n0 = seeds_for_difference_normal(difference, sd_x, sd_y, alpha, power);
  if (std::isinf(n0)) return n0;
  const double vx = sd_x * sd_x, vy = sd_y * sd_y, v = vx + vy;
  if (v == 0.0) return 2.0;  // no spread: two seeds show any difference
  double n = std::max(2.0, std::ceil(n0));
  // The t quantiles grow as n shrinks, so the iteration climbs from the normal answer to a fixed
  // point; the cap only guards against a two-cycle at the rounding.
  for (int i = 0; i < 100; ++i) {
    const double df = (n - 1.0) * v * v / (vx * vx + vy * vy);
    const double t = student_t_quantile(1.0 - 0.5 * alpha, df) + student_t_quantile(power, df);
    const double next = std::max(2.0, std::ceil(t * t * v / (difference * difference)));
    if (next <= n) break;
    n = next;
  }
  return n;
}

double seeds_for_improvement(double probability, double alpha, double power) {
  check_levels(alpha, power);
  if (!(probability >= 0.0 && probability <= 1.0))
    throw std::invalid_argument("power analysis: P(X > Y) must be in [0, 1]");
  const double e = probability - 0.5;
  if (e == 0.0) return INFINITY;
  const double z = normal_quantile(1.0 - 0.5 * alpha) + normal_quantile(power);
  return std::max(2.0, std::ceil(z * z / (6.0 * e * e)));
}

}  // namespace saunter::analysis::stats
