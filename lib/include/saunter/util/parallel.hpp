#pragma once
/// The parallel loop every saunter job runs on: `count` independent items on a thread budget,
/// handed out one at a time (dynamic load balancing: a falling basin cell ends in one step, a
/// converging one takes fifty), with per-worker state, a stop flag and exception propagation.
/// Built on oneTBB, which stays out of this header: the body is a type-erased std::function,
/// whose call costs nanoseconds against items of microseconds to milliseconds.
#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace saunter {

/// The number of threads a budget stands for: `threads` itself if > 0, and if 0 every core the
/// process may run on (its CPU affinity). The one place where "0 = all cores" is resolved.
/// Throws OptionError (field "threads") if `threads` < 0.
int resolve_threads(int threads);

/// How a loop runs.
struct ParallelOptions {
  /// Thread budget, >= 0: at most this many items run at once, the calling thread included; 0 = all
  /// cores (resolve_threads). 1 runs every item inline in the calling thread, in index order.
  int threads = 0;
  /// Checked before each item starts: once it reads true, no further item starts; the items
  /// already running finish (their results are kept) and the loop returns.
  const std::atomic<bool>* stop = nullptr;
};

/// Runs body(item, worker) for each item in [0, count), at most `workers(opt, count)` at a time.
/// - Items start in increasing index order (each worker takes the lowest item not yet taken), so
///   the items that ran are always 0 .. n-1 for the n returned, also when stopped.
/// - `worker` in [0, workers(opt, count)) names the worker slot running the item: no two items
///   running at the same time share it (index per-worker state with it, see WorkerLocal).
/// - The first exception thrown by a body ends the loop (items not started are skipped, running
///   ones finish) and is rethrown here, with its own type.
/// - A body may itself run a parallel loop: each loop runs in its own oneTBB arena, so a waiting
///   worker never picks up an item of the outer loop.
/// Returns the number of items that ran (count unless stopped). Throws std::invalid_argument if
/// count < 0, OptionError if opt.threads < 0.
long parallel_for(long count, const ParallelOptions& opt, const std::function<void(long item, int worker)>& body);

/// The same for bodies that need no per-worker state.
inline long parallel_for(long count, const ParallelOptions& opt, const std::function<void(long item)>& body) {
  return parallel_for(count, opt, [&body](long item, int) { body(item); });
}

/// Inside a body: whether its loop is ending (another body threw, or the stop flag was seen), so
/// that a long body (a chunk of many slopes) can return early. False outside a parallel loop; in a
/// loop run inline (threads == 1), where no other body can end it, it reports the enclosing loop.
bool parallel_cancelled();

/// Worker slots a loop of `count` items uses: resolve_threads(opt.threads), but no more than the
/// items (and at least 1).
int workers(const ParallelOptions& opt, long count);

/// The thread budget of a parallel loop inside each item of an outer loop of `count` items (a
/// slope's basin map inside a sweep over slopes): 1 when the outer loop runs more than one item at
/// a time, else the outer budget (a lone item, such as the last slope left, takes every thread).
int inner_threads(const ParallelOptions& outer, long count);

/// One T per worker slot of a loop, made by `make` the first time that worker asks for it (so a
/// worker that never runs an item builds nothing), then reused for every item the slot runs. Not
/// thread-safe across slots by design: each slot is only ever used by the worker holding it.
template <class T>
class WorkerLocal {
 public:
  /// `make` returns a new T (T need be neither copyable nor movable); `opt` and `count` as given
  /// to the loop.
  WorkerLocal(const ParallelOptions& opt, long count, std::function<std::unique_ptr<T>()> make)
      : make_(std::move(make)), slots_(static_cast<std::size_t>(workers(opt, count))) {}

  /// The state of worker slot `worker` (as passed to the loop's body), made on first use.
  T& get(int worker) {
    if (worker < 0 || static_cast<std::size_t>(worker) >= slots_.size())
      throw std::logic_error("WorkerLocal: worker " + std::to_string(worker) + " is not a slot of this loop");
    auto& s = slots_[static_cast<std::size_t>(worker)];
    if (!s) s = make_();
    return *s;
  }
  /// How many states were made so far.
  int created() const {
    int n = 0;
    for (const auto& s : slots_) n += s != nullptr;
    return n;
  }

 private:
  std::function<std::unique_ptr<T>()> make_;
  std::vector<std::unique_ptr<T>> slots_;
};

}  // namespace saunter
