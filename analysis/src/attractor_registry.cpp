#include "saunter/analysis/attractor_registry.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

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

AttractorRegistry::AttractorRegistry(double match_tol, const std::vector<Attractor>& known) : match_tol_(match_tol) {
  list_ = known;
  std::sort(list_.begin(), list_.end(), [](const Attractor& x, const Attractor& y) { return x.id < y.id; });
  for (std::size_t i = 0; i < list_.size(); ++i) {
    if (i > 0 && list_[i].id == list_[i - 1].id) throw std::logic_error("AttractorRegistry: duplicate id");
    next_id_ = std::max(next_id_, list_[i].id + 1);
  }
  version_.store(static_cast<long>(list_.size()), std::memory_order_release);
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

// ---- ordered discovery ----------------------------------------------------------------------

OrderedAttractorDiscovery::OrderedAttractorDiscovery(double match_tol, long items, std::vector<Attractor> known,
                                                     Commit commit)
    : match_tol_(match_tol), commit_(std::move(commit)), slots_(static_cast<std::size_t>(std::max(0L, items))) {
  committed_ = AttractorRegistry(match_tol, known).snapshot();  // id order, ids checked
}

std::vector<Attractor> OrderedAttractorDiscovery::run_against(long item, const std::vector<Attractor>& known,
                                                              const Run& run) const {
  AttractorRegistry reg(match_tol_, known);
  run(item, reg);
  // New attractors get ids above every known one, so they follow the known ones in id order.
  std::vector<Attractor> all = reg.snapshot();
  return {all.begin() + static_cast<std::ptrdiff_t>(known.size()), all.end()};
}

void OrderedAttractorDiscovery::process(long item, const Run& run) {
  if (item < 0 || item >= static_cast<long>(slots_.size()))
    throw std::logic_error("OrderedAttractorDiscovery: item " + std::to_string(item) + " out of range");
  std::vector<Attractor> known;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (slots_[static_cast<std::size_t>(item)].state != Slot::pending)
      throw std::logic_error("OrderedAttractorDiscovery: item " + std::to_string(item) + " processed twice");
    known = committed_;
  }
  std::vector<Attractor> found = run_against(item, known, run);
  deliver(item, known.size(), std::move(found), run);
}

std::vector<Attractor> OrderedAttractorDiscovery::known() const {
  std::lock_guard<std::mutex> lock(mu_);
  return committed_;
}

void OrderedAttractorDiscovery::deliver(long item, std::size_t seen, std::vector<Attractor> found, const Run& run) {
  if (item < 0 || item >= static_cast<long>(slots_.size()))
    throw std::logic_error("OrderedAttractorDiscovery: item " + std::to_string(item) + " out of range");
  std::unique_lock<std::mutex> lock(mu_);
  Slot& mine = slots_[static_cast<std::size_t>(item)];
  if (mine.state != Slot::pending || seen > committed_.size())
    throw std::logic_error("OrderedAttractorDiscovery: item " + std::to_string(item) + " delivered twice or ahead");
  mine.state = Slot::ran;
  mine.seen = seen;
  mine.found = std::move(found);
  // Commit in index order as far as items have run. Nothing commits past an item that has not, so
  // the committed attractors only grow at the front of the line.
  while (next_ < static_cast<long>(slots_.size()) && slots_[static_cast<std::size_t>(next_)].state == Slot::ran) {
    Slot& s = slots_[static_cast<std::size_t>(next_)];
    if (s.seen != committed_.size()) {
      // It ran before an earlier item's attractors were committed: run it again against exactly
      // the attractors of the items before it (committed_ cannot change meanwhile: next_ waits).
      s.state = Slot::running_again;
      ++reruns_;
      const std::vector<Attractor> now = committed_;
      const long again = next_;
      lock.unlock();
      std::vector<Attractor> f = run_against(again, now, run);
      lock.lock();
      s.found = std::move(f);
      s.seen = now.size();
      s.state = Slot::ran;
    }
    committed_.insert(committed_.end(), s.found.begin(), s.found.end());
    if (commit_) commit_(next_, s.found);
    std::vector<Attractor>().swap(s.found);
    ++next_;
  }
}

long OrderedAttractorDiscovery::committed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return next_;
}

std::vector<Attractor> OrderedAttractorDiscovery::attractors() const {
  std::lock_guard<std::mutex> lock(mu_);
  return committed_;
}

long OrderedAttractorDiscovery::reruns() const {
  std::lock_guard<std::mutex> lock(mu_);
  return reruns_;
}

}  // namespace saunter::analysis
