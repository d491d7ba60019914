#include "saunter/analysis/attractor_registry.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "saunter/analysis/fixed_point.hpp"

namespace saunter::analysis {

namespace {

bool lex_less(const StateVector& a, const StateVector& b) {
  for (Eigen::Index i = 0; i < a.size() && i < b.size(); ++i)
    if (a[i] != b[i]) return a[i] < b[i];
  return a.size() < b.size();
}

}  // namespace

void canonicalise(Attractor& a) {
  if (a.orbit.empty()) return;
  std::size_t first = 0;
  for (std::size_t i = 1; i < a.orbit.size(); ++i)
    if (lex_less(a.orbit[i], a.orbit[first])) first = i;
  std::rotate(a.orbit.begin(), a.orbit.begin() + static_cast<std::ptrdiff_t>(first), a.orbit.end());
  if (a.step_periods.size() == a.orbit.size())
    std::rotate(a.step_periods.begin(), a.step_periods.begin() + static_cast<std::ptrdiff_t>(first), a.step_periods.end());
}

Attractor attractor_from_fixed_point(const FixedPoint& fp) {
  Attractor a;
  a.period = fp.period;
  a.orbit = fp.orbit;
  a.step_periods = fp.step_periods;
  a.gait_period = fp.gait_period;
  a.multipliers = fp.floquet.multipliers;
  a.spectral_radius = fp.floquet.spectral_radius;
  canonicalise(a);
  return a;
}

double distance_to_orbit(const StateVector& s, const Attractor& a) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& p : a.orbit) d = std::min(d, (s - p).cwiseAbs().maxCoeff());
  return d;
}

bool same_attractor(const Attractor& a, const Attractor& b, double tol) {
  if (a.period != b.period || a.orbit.size() != b.orbit.size()) return false;
  for (const auto& p : a.orbit)
    if (!(distance_to_orbit(p, b) <= tol)) return false;
  for (const auto& p : b.orbit)
    if (!(distance_to_orbit(p, a) <= tol)) return false;
  return true;
}

bool attractor_less(const Attractor& a, const Attractor& b) {
  if (!a.orbit.empty() && !b.orbit.empty()) {
    if (lex_less(a.orbit[0], b.orbit[0])) return true;
    if (lex_less(b.orbit[0], a.orbit[0])) return false;
  }
  return a.period < b.period;
}

int AttractorRegistry::add(Attractor a, const std::function<void(const Attractor&)>& on_new) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& b : list_)
    if (same_attractor(a, b, match_tol_)) return b.id;
  a.id = next_id_++;
  list_.push_back(std::move(a));
  if (on_new) on_new(list_.back());
  version_.fetch_add(1, std::memory_order_acq_rel);
  return list_.back().id;
}

void AttractorRegistry::restore(const Attractor& a) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& b : list_)
    if (b.id == a.id) throw std::logic_error("AttractorRegistry::restore: duplicate id");
  list_.push_back(a);
  std::sort(list_.begin(), list_.end(), [](const Attractor& x, const Attractor& y) { return x.id < y.id; });
  next_id_ = std::max(next_id_, a.id + 1);
  version_.fetch_add(1, std::memory_order_acq_rel);
}

std::vector<Attractor> AttractorRegistry::snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return list_;
}

}  // namespace saunter::analysis
