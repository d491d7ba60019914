#pragma once
/// Attractors found while mapping a basin: stable periodic gaits, each stored once with a stable id.
/// Orbits are canonicalised (rotated to start at their lexicographically smallest point) and two
/// orbits of one period are the same attractor when every point of one lies within the match
/// tolerance (max-norm) of a point of the other.
#include <atomic>
#include <complex>
#include <functional>
#include <mutex>
#include <vector>

#include "saunter/model/state_vector.hpp"

namespace saunter::analysis {

struct FixedPoint;

/// A stable periodic gait (period >= 1) on the section.
struct Attractor {
  int id = 0;                              ///< >= 1
  int period = 1;
  std::vector<StateVector> orbit;          ///< the period's section states, canonical order
  std::vector<double> step_periods;        ///< one per orbit point (the step starting there)
  double gait_period = 0.0;                ///< sum of the step periods
  std::vector<std::complex<double>> multipliers;  ///< Floquet multipliers of P^period, largest first
  double spectral_radius = 0.0;
};

/// Rotates a periodic orbit (and its step periods) to start at its lexicographically smallest point.
void canonicalise(Attractor& a);
/// An attractor from a converged fixed point of period fp.period (canonicalised, id 0).
Attractor attractor_from_fixed_point(const FixedPoint& fp);
/// Max-norm distance from s to the nearest point of the orbit.
double distance_to_orbit(const StateVector& s, const Attractor& a);
/// Whether two orbits are the same attractor (same period, every point within tol of the other orbit).
bool same_attractor(const Attractor& a, const Attractor& b, double tol);
/// Lexicographic order of the canonical first points (then the period): the order of final ids.
bool attractor_less(const Attractor& a, const Attractor& b);

/// The attractors of one map, shared by its worker threads.
class AttractorRegistry {
 public:
  explicit AttractorRegistry(double match_tol) : match_tol_(match_tol) {}
  /// The id of the registered attractor matching `a`, registering it (with the next id) if none
  /// does. `on_new` is called with the new attractor under the registry's lock (so that it is
  /// recorded before any cell referring to it). Thread-safe.
  int add(Attractor a, const std::function<void(const Attractor&)>& on_new = {});
  /// Registers an attractor with its own id (resuming); ids must be unique.
  void restore(const Attractor& a);
  /// A copy of the registered attractors, in id order. Thread-safe.
  std::vector<Attractor> snapshot() const;
  /// Changes whenever an attractor is added (cheap check before refreshing a snapshot).
  long version() const { return version_.load(std::memory_order_acquire); }
  double match_tol() const { return match_tol_; }

 private:
  double match_tol_;
  mutable std::mutex mu_;
  std::vector<Attractor> list_;
  int next_id_ = 1;
  std::atomic<long> version_{0};
};

}  // namespace saunter::analysis
