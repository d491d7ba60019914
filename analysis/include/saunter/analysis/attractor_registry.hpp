#pragma once
/// Attractors found while mapping a basin: stable periodic gaits, each stored once with a stable id.
/// Orbits are canonicalised (rotated to start at their lexicographically smallest point) and two
/// orbits of one period are the same attractor when every point of one lies within the match
/// tolerance (max-norm) of a point of the other. OrderedAttractorDiscovery lets parallel work find
/// them with the result of working in index order.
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
  /// A registry holding `known` (distinct ids, any order), as if restored one by one.
  AttractorRegistry(double match_tol, const std::vector<Attractor>& known);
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

/// Attractor discovery by items of work (the rows of a direct map, the cell groups of a cell
/// mapping) that run in parallel, with exactly the results of running them one after another in
/// index order with one registry: item i sees the attractors found by items 0 .. i-1, with the
/// orbits those items polished, and the ids they were given, whatever the thread count and timing.
///
/// Each item runs against a registry holding the attractors committed so far; items are committed
/// in index order. An item that ran before the commit of an earlier item that found an attractor
/// did not see it, so it is run again against the committed attractors (which are then exactly those
/// of items 0 .. i-1) before it commits. Attractors are found by few items, so only the few items in
/// flight at those moments run twice, provided items start roughly in index order (parallel_for
/// starts them so).
class OrderedAttractorDiscovery {
 public:
  /// Runs one item against a registry and keeps its result where the caller will find it (a second
  /// run of the item replaces the first). Must be a function of the item and the registry's
  /// attractors only: not of what ran before on this thread.
  using Run = std::function<void(long item, AttractorRegistry& registry)>;
  /// Called once per item, in index order and never concurrently, when its result is final, with
  /// the attractors it added (their ids are final): write checkpoints or progress here.
  using Commit = std::function<void(long item, const std::vector<Attractor>& found)>;

  /// `items` items; `known`: attractors given before item 0 (resuming), with their ids.
  OrderedAttractorDiscovery(double match_tol, long items, std::vector<Attractor> known = {}, Commit commit = {});

  /// Runs item `item` with `run` (once per item, from any thread), and commits every item that can
  /// be, running again those that need it (with `run`, on this thread).
  void process(long item, const Run& run);
  /// The attractors committed so far, in id order: what an item run now elsewhere (another
  /// process) runs against.
  std::vector<Attractor> known() const;
  /// Runs one item against `known` (a snapshot of known()) with `run` and returns the attractors it
  /// added, as process() does: the part of process() another process can do.
  std::vector<Attractor> run_against(long item, const std::vector<Attractor>& known, const Run& run) const;
  /// Takes in an item run elsewhere against the first `seen` committed attractors, which added
  /// `found`, and commits what can be, as process() does (with `run` for an item that must run again).
  void deliver(long item, std::size_t seen, std::vector<Attractor> found, const Run& run);

  /// Items committed: items 0 .. committed() - 1 (all of them unless a stop or an exception
  /// ended the loop early).
  long committed() const;
  /// The attractors given and committed, in id order.
  std::vector<Attractor> attractors() const;
  /// Items that had to run a second time.
  long reruns() const;

 private:
  struct Slot {
    enum State { pending, ran, running_again } state = pending;
    std::size_t seen = 0;         // committed attractors it ran against
    std::vector<Attractor> found; // attractors it added
  };

  double match_tol_;
  Commit commit_;
  mutable std::mutex mu_;
  std::vector<Attractor> committed_;
  std::vector<Slot> slots_;
  long next_ = 0;
  long reruns_ = 0;
};

}  // namespace saunter::analysis
