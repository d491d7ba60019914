#include "saunter/analysis/stats/welch_test.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "saunter/analysis/stats/distributions.hpp"

namespace saunter::analysis::stats {
namespace {

struct Moments {
  double n = 0.0, mean = 0.0, var = 0.0;  // var: the unbiased sample variance
};

Moments moments(const std::vector<double>& v, const char* which) {
  if (v.size() < 2) throw std::invalid_argument(std::string("welch_test: ") + which + " needs at least 2 scores");
  Moments m;
  m.n = static_cast<double>(v.size());
  for (double x : v) {
    if (!std::isfinite(x)) throw std::invalid_argument(std::string("welch_test: ") + which + " has a non-finite score");
    m.mean += x;
  }
  m.mean /= m.n;
  for (double x : v) m.var += (x - m.mean) * (x - m.mean);
  m.var /= m.n - 1.0;
  return m;
}

}  // namespace

WelchTest welch_test(const std::vector<double>& x, const std::vector<double>& y) {
  const Moments a = moments(x, "x"), b = moments(y, "y");
  const double ea = a.var / a.n, eb = b.var / b.n, se2 = ea + eb;
  if (!(se2 > 0.0)) throw std::invalid_argument("welch_test: both samples have zero variance; t is undefined");
  WelchTest w;
  w.difference = a.mean - b.mean;
  w.t = w.difference / std::sqrt(se2);
  w.df = se2 * se2 / (ea * ea / (a.n - 1.0) + eb * eb / (b.n - 1.0));
  w.p = student_t_two_sided(w.t, w.df);
  return w;
}

}  // namespace saunter::analysis::stats
