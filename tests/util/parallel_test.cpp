// The parallel loop: coverage, order, per-worker state, budget, stop flag, exceptions. No timing
// assertions: where a test needs items to overlap it makes them wait for an event instead.
#include "saunter/util/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/util/option_error.hpp"

namespace saunter {
namespace {

// Budgets below, at and above the 2 cores of the CI machine.
const int kBudgets[] = {1, 2, 3, 4, 0};

// A few microseconds of work that the optimiser cannot drop.
void busy(long item) {
  volatile double x = 0.0;
  for (long k = 0; k < 200 + item % 7 * 300; ++k) x = x + 1e-9 * static_cast<double>(k);
}

TEST(ResolveThreads, ZeroIsAllCoresPositiveIsItselfNegativeIsRefused) {
  EXPECT_GE(resolve_threads(0), 1);
  EXPECT_EQ(resolve_threads(1), 1);
  EXPECT_EQ(resolve_threads(7), 7);
  try {
    resolve_threads(-1);
    FAIL() << "accepted threads = -1";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "threads");
    EXPECT_NE(std::string(e.what()).find("threads = -1"), std::string::npos) << e.what();
  }
}

TEST(ParallelFor, WorkersAreTheBudgetButNoMoreThanTheItems) {
  EXPECT_EQ(workers({3, nullptr}, 10), 3);
  EXPECT_EQ(workers({8, nullptr}, 5), 5);
  EXPECT_EQ(workers({4, nullptr}, 0), 1);
  EXPECT_EQ(workers({0, nullptr}, 1000), resolve_threads(0));
}

TEST(ParallelFor, VisitsEveryItemExactlyOnce) {
  for (int t : kBudgets) {
    const long n = 2000;
    std::vector<std::atomic<int>> visits(n);
    const long ran = parallel_for(n, {t, nullptr}, [&](long i) {
      busy(i);
      visits[static_cast<std::size_t>(i)].fetch_add(1);
    });
    EXPECT_EQ(ran, n) << "threads " << t;
    for (long i = 0; i < n; ++i) ASSERT_EQ(visits[static_cast<std::size_t>(i)].load(), 1) << "item " << i << ", threads " << t;
  }
}

TEST(ParallelFor, NoItemsAndBadCounts) {
  int calls = 0;
  EXPECT_EQ(parallel_for(0, {2, nullptr}, [&](long) { ++calls; }), 0);
  EXPECT_EQ(calls, 0);
  EXPECT_THROW(parallel_for(-1, {2, nullptr}, [](long) {}), std::invalid_argument);
  EXPECT_THROW(parallel_for(3, {-2, nullptr}, [](long) {}), std::invalid_argument);
}

TEST(ParallelFor, OneThreadRunsInlineInIndexOrder) {
  const auto caller = std::this_thread::get_id();
  std::vector<long> order;
  bool same_thread = true;
  parallel_for(50, {1, nullptr}, [&](long i, int worker) {
    same_thread = same_thread && std::this_thread::get_id() == caller && worker == 0;
    order.push_back(i);
  });
  EXPECT_TRUE(same_thread);
  ASSERT_EQ(order.size(), 50u);
  for (long i = 0; i < 50; ++i) EXPECT_EQ(order[static_cast<std::size_t>(i)], i);
}

TEST(ParallelFor, NeverRunsMoreItemsAtOnceThanTheBudget) {
  for (int t : {1, 2, 3}) {
    std::atomic<int> running{0}, most{0};
    std::atomic<bool> bad_worker{false};
    parallel_for(400, {t, nullptr}, [&](long i, int worker) {
      if (worker < 0 || worker >= t) bad_worker = true;
      const int now = running.fetch_add(1) + 1;
      for (int m = most.load(); now > m && !most.compare_exchange_weak(m, now);) {
      }
      busy(i);
      running.fetch_sub(1);
    });
    EXPECT_LE(most.load(), t) << "threads " << t;
    EXPECT_GE(most.load(), 1);
    EXPECT_FALSE(bad_worker.load()) << "worker index outside [0, " << t << ")";
  }
}

// Per-worker state: made lazily, at most once per worker slot, never used by two items at once.
struct State {
  std::atomic<int> in_use{0};
  long items = 0;
};

TEST(WorkerLocal, OneStatePerWorkerMadeOnFirstUseNeverShared) {
  for (int t : kBudgets) {
    const ParallelOptions opt{t, nullptr};
    const long n = 1000;
    std::atomic<int> made{0};
    WorkerLocal<State> local(opt, n, [&] {
      made.fetch_add(1);
      return std::make_unique<State>();
    });
    std::atomic<bool> shared{false};
    std::atomic<long> total{0};
    parallel_for(n, opt, [&](long i, int worker) {
      State& s = local.get(worker);
      if (s.in_use.fetch_add(1) != 0) shared = true;
      busy(i);
      ++s.items;
      total.fetch_add(1);
      s.in_use.fetch_sub(1);
    });
    EXPECT_FALSE(shared.load()) << "threads " << t;
    EXPECT_GE(made.load(), 1);
    EXPECT_LE(made.load(), workers(opt, n)) << "threads " << t;
    EXPECT_EQ(local.created(), made.load());
    EXPECT_EQ(total.load(), n);
  }
  // A loop of one item needs one state, whatever the budget.
  std::atomic<int> made{0};
  const ParallelOptions four{4, nullptr};
  WorkerLocal<State> local(four, 1, [&] {
    made.fetch_add(1);
    return std::make_unique<State>();
  });
  parallel_for(1, four, [&](long, int w) { ++local.get(w).items; });
  EXPECT_EQ(made.load(), 1);
  EXPECT_THROW(local.get(1), std::logic_error);
}

TEST(ParallelFor, TheFirstExceptionEndsTheLoopAndIsRethrownWithItsType) {
  for (int t : kBudgets) {
    const long n = 100000;
    std::atomic<long> visited{0};
    std::atomic<bool> thrown{false};
    const int nw = workers({t, nullptr}, n);
    try {
      parallel_for(n, {t, nullptr}, [&](long i) {
        visited.fetch_add(1);
        if (i == 0) {
          thrown = true;
          throw std::domain_error("item 0 failed");
        }
        // Every other item that starts waits until the loop is being cancelled, so the bound below
        // does not depend on timing: after the cancellation no item starts.
        if (nw > 1)
          while (!parallel_cancelled()) std::this_thread::yield();
      });
      FAIL() << "no exception, threads " << t;
    } catch (const std::domain_error& e) {
      EXPECT_STREQ(e.what(), "item 0 failed");
    }
    EXPECT_TRUE(thrown.load());
    EXPECT_LE(visited.load(), nw) << "threads " << t;
  }
}

TEST(ParallelFor, AnExceptionInALaterItemKeepsTheItemsBefore) {
  std::vector<char> done(100, 0);
  EXPECT_THROW(parallel_for(100, {1, nullptr},
                            [&](long i) {
                              if (i == 40) throw std::runtime_error("x");
                              done[static_cast<std::size_t>(i)] = 1;
                            }),
               std::runtime_error);
  EXPECT_EQ(std::count(done.begin(), done.end(), 1), 40);
  EXPECT_EQ(std::count(done.begin(), done.begin() + 40, 1), 40);
}

TEST(ParallelFor, TheStopFlagSkipsTheItemsNotStartedAndKeepsAPrefix) {
  for (int t : kBudgets) {
    const long n = 100000, trigger = 5;
    std::atomic<bool> stop{false};
    std::vector<std::atomic<int>> visits(n);
    const int nw = workers({t, nullptr}, n);
    const long ran = parallel_for(n, {t, &stop}, [&](long i) {
      if (i == trigger) stop = true;
      // Items after the trigger wait for it: the count of items that ran is then bounded without
      // relying on timing (each other worker may have passed its check before the flag was set).
      if (i > trigger)
        while (!stop.load()) std::this_thread::yield();
      visits[static_cast<std::size_t>(i)].fetch_add(1);
    });
    EXPECT_GT(ran, trigger) << "threads " << t;
    EXPECT_LE(ran, trigger + nw) << "threads " << t;
    for (long i = 0; i < n; ++i) ASSERT_EQ(visits[static_cast<std::size_t>(i)].load(), i < ran ? 1 : 0) << "item " << i;
  }
  // Set before the loop: nothing runs.
  std::atomic<bool> stop{true};
  EXPECT_EQ(parallel_for(10, {2, &stop}, [](long) { FAIL(); }), 0);
  EXPECT_EQ(parallel_for(10, {1, &stop}, [](long) { FAIL(); }), 0);
}

TEST(ParallelFor, NestedLoopsRunEveryInnerItem) {
  std::vector<std::atomic<int>> visits(8 * 300);
  std::atomic<bool> shared{false};
  const ParallelOptions outer{2, nullptr};
  WorkerLocal<State> local(outer, 8, [] { return std::make_unique<State>(); });
  parallel_for(8, outer, [&](long i, int w) {
    State& s = local.get(w);
    if (s.in_use.fetch_add(1) != 0) shared = true;  // an outer item stolen by a waiting worker would share it
    parallel_for(300, {2, nullptr}, [&](long j) {
      busy(j);
      visits[static_cast<std::size_t>(i * 300 + j)].fetch_add(1);
    });
    s.in_use.fetch_sub(1);
  });
  EXPECT_FALSE(shared.load());
  for (const auto& v : visits) ASSERT_EQ(v.load(), 1);
}

}  // namespace
}  // namespace saunter
