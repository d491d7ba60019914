#include "saunter/util/parallel.hpp"

#include <algorithm>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#include "saunter/util/option_error.hpp"

// ThreadSanitizer cannot see the synchronisation inside libtbb.so (it is not instrumented): the
// caller's writes before a loop and the tasks' writes before it returns would look like races.
// Under TSan the loop states these two hand-offs with its annotations (which touch no memory);
// in every other build they compile to nothing.
#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#include <sanitizer/tsan_interface.h>
#define SAUNTER_TSAN_RELEASE(p) __tsan_release(p)
#define SAUNTER_TSAN_ACQUIRE(p) __tsan_acquire(p)
#endif
#endif
#ifndef SAUNTER_TSAN_RELEASE
#define SAUNTER_TSAN_RELEASE(p) ((void)(p))
#define SAUNTER_TSAN_ACQUIRE(p) ((void)(p))
#endif

namespace saunter {

int resolve_threads(int threads) {
  require_option(threads >= 0, "threads", std::to_string(threads), "must be >= 0 (0 = all cores)");
  // oneTBB's default concurrency honours the process's CPU affinity (taskset, cpusets), which
  // std::thread::hardware_concurrency() does not.
  return threads > 0 ? threads : std::max(1, tbb::info::default_concurrency());
}

int workers(const ParallelOptions& opt, long count) {
  return static_cast<int>(std::clamp<long>(resolve_threads(opt.threads), 1L, std::max(1L, count)));
}

int inner_threads(const ParallelOptions& outer, long count) { return workers(outer, count) > 1 ? 1 : outer.threads; }

bool parallel_cancelled() { return tbb::is_current_task_group_canceling(); }

long parallel_for(long count, const ParallelOptions& opt, const std::function<void(long, int)>& body) {
  if (count < 0) throw std::invalid_argument("parallel_for: count = " + std::to_string(count) + ": must be >= 0");
  const int nw = workers(opt, count);
  auto stopped = [&opt] { return opt.stop && opt.stop->load(); };
  if (nw == 1) {
    long i = 0;
    for (; i < count && !stopped(); ++i) body(i, 0);
    return i;
  }

  // One task per item, but each task runs the lowest item not yet taken rather than the index
  // TBB's range splitting gives it: items then start in index order (what callers that commit
  // results in order rely on), while TBB still balances the load and, on an exception, cancels
  // the tasks not yet started and rethrows in this thread.
  std::atomic<long> next{0};
  SAUNTER_TSAN_RELEASE(&next);  // the caller's writes, to every task
  tbb::task_group_context ctx;
  tbb::task_arena arena(nw);  // its own arena: the budget, and no stealing across nested loops
  auto run = [&] {
    tbb::parallel_for(
        tbb::blocked_range<long>(0, count, 1),
        [&](const tbb::blocked_range<long>& r) {
          SAUNTER_TSAN_ACQUIRE(&next);
          struct Done {  // this task's writes, to the caller once the loop returns (or throws)
            std::atomic<long>* n;
            ~Done() { SAUNTER_TSAN_RELEASE(n); }
          } done{&next};
          for (long k = r.begin(); k != r.end(); ++k) {
            if (stopped()) {
              ctx.cancel_group_execution();  // skip the remaining tasks instead of visiting each
              return;
            }
            const long i = next.fetch_add(1, std::memory_order_relaxed);
            if (i >= count) return;
            body(i, tbb::this_task_arena::current_thread_index());
          }
        },
        tbb::simple_partitioner{}, ctx);
  };
  try {
    arena.execute(run);
  } catch (...) {
    SAUNTER_TSAN_ACQUIRE(&next);
    throw;
  }
  SAUNTER_TSAN_ACQUIRE(&next);
  return std::min(next.load(), count);
}

}  // namespace saunter
