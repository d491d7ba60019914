#include <cmath>
#include <vector>

#include "detail/generic_direction.hpp"
#include "detail/repeating_period.hpp"
#include "saunter/analysis/floquet.hpp"
#include "saunter/analysis/orbit_diagram.hpp"

// What an orbit diagram measures of a recorded orbit: its distinct points, its period, and its
// Lyapunov exponent (exact for a cycle, Benettin's estimate in blocks otherwise).
namespace saunter::analysis {

using detail::generic_direction;
using detail::repeating_period;

int count_distinct_points(const std::vector<StateVector>& states, double tol) {
  std::vector<const StateVector*> centres;
  for (const StateVector& s : states) {
    bool found = false;
    for (const StateVector* c : centres)
      if ((s - *c).cwiseAbs().maxCoeff() <= tol) {
        found = true;
        break;
      }
    if (!found) centres.push_back(&s);
  }
  return static_cast<int>(centres.size());
}

std::optional<int> orbit_period(const std::vector<StateVector>& states, double tol) {
  return repeating_period(
      static_cast<int>(states.size()), [&](int k) -> const StateVector& { return states[static_cast<std::size_t>(k)]; },
      tol);
}

double benettin_exponent(const std::vector<StateMatrix>& jacobians) {
  if (jacobians.empty()) return NAN;
  const Eigen::Index d = jacobians.front().cols();
  // A fixed generic start vector (no random draw), so the estimate is reproducible.
  Eigen::VectorXd v = generic_direction(d), w(d);
  double sum = 0.0;
  for (const StateMatrix& J : jacobians) {
    w.noalias() = J * v;
    v.swap(w);
    const double nv = v.norm();
    if (!(nv > 0.0) || !std::isfinite(nv)) return nv == 0.0 ? -INFINITY : NAN;
    sum += std::log(nv);
    v /= nv;
  }
  return sum / static_cast<double>(jacobians.size());
}

double periodic_orbit_exponent(const std::vector<StateMatrix>& jacobians, int p) {
  const int n = static_cast<int>(jacobians.size());
  if (p < 1 || p > n) return NAN;
  StateMatrix P = jacobians[static_cast<std::size_t>(n - p)];
  for (int k = n - p + 1; k < n; ++k) P = (jacobians[static_cast<std::size_t>(k)] * P).eval();
  if (!P.allFinite()) return NAN;
  return std::log(floquet(P).spectral_radius) / static_cast<double>(p);
}

// ---- Lyapunov blocks ----------------------------------------------------------------------

LyapunovBlocks::LyapunovBlocks(long block) : block_(block) {
  if (block < 1) throw std::invalid_argument("LyapunovBlocks: block must be >= 1");
}

void LyapunovBlocks::add(const StateMatrix& J) {
  if (!ok_) return;
  if (v_.size() == 0) v_ = generic_direction(J.cols()), w_.resize(J.cols());
  w_.noalias() = J * v_;
  v_.swap(w_);
  const double nv = v_.norm();
  if (!(nv > 0.0) || !std::isfinite(nv)) {
    ok_ = false;
    return;
  }
  const double g = std::log(nv);
  v_ /= nv;
  ++steps_;
  total_ += g;
  block_sum_ += g;
  if (++in_block_ == block_) {
    // The first block is the warm-up: the tangent vector is still turning towards the leading
    // direction, which biases its growth.
    if (steps_ > block_) means_.push_back(block_sum_ / static_cast<double>(block_));
    in_block_ = 0;
    block_sum_ = 0.0;
  }
}

double LyapunovBlocks::mean() const {
  if (means_.empty()) return NAN;
  double s = 0.0;
  for (double m : means_) s += m;
  return s / static_cast<double>(means_.size());
}

double LyapunovBlocks::error() const {
  const std::size_t n = means_.size();
  if (n < 2) return NAN;
  const double m = mean();
  double ss = 0.0;
  for (double x : means_) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
}

double LyapunovBlocks::benettin() const { return steps_ > 0 ? total_ / static_cast<double>(steps_) : NAN; }

bool LyapunovBlocks::decided() const {
  return ok_ && (lyapunov_beyond_zero(mean(), error(), blocks(), 1) || lyapunov_beyond_zero(mean(), error(), blocks(), -1));
}

}  // namespace saunter::analysis
