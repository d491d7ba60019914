// OrderedAttractorDiscovery: items run in parallel give the results of running them in index order
// with one registry (which item registers an attractor, its orbit, its id), and an item that ran
// before an earlier item's attractor was committed runs again.
#include "saunter/analysis/attractor_registry.hpp"

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/util/parallel.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

using test::vec;

constexpr double kTol = 1e-8;

// An attractor that matches every other of the same key (within kTol) but records, far below
// the tolerance, which item made it: so a test sees whose orbit was kept.
Attractor keyed(int key, long item) {
  Attractor a;
  a.period = 1;
  a.orbit = {vec({static_cast<double>(key), 1e-12 * static_cast<double>(item)})};
  a.step_periods = {1.0};
  a.gait_period = 1.0;
  return a;
}

// The work of an item: look its key up, registering it if nobody has; a few keys repeat often,
// others rarely, like attractors of a basin.
int key_of(long i) { return static_cast<int>((i * 7919) % 23 % 6); }

struct Outcome {
  std::vector<int> id;             // per item: the id its key got
  std::vector<Attractor> attractors;
  std::vector<long> commit_order;
  long reruns = 0;
};

Outcome run_all(long n, int threads, std::vector<Attractor> known = {}) {
  Outcome out;
  out.id.assign(static_cast<std::size_t>(n), 0);
  OrderedAttractorDiscovery d(kTol, n, known, [&](long item, const std::vector<Attractor>&) {
    out.commit_order.push_back(item);
  });
  parallel_for(n, {threads, nullptr}, [&](long i) {
    d.process(i, [&](long item, AttractorRegistry& reg) {
      out.id[static_cast<std::size_t>(item)] = reg.add(keyed(key_of(item), item));
    });
  });
  EXPECT_EQ(d.committed(), n);
  out.attractors = d.attractors();
  out.reruns = d.reruns();
  return out;
}

void expect_identical(const std::vector<Attractor>& a, const std::vector<Attractor>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].id, b[k].id);
    ASSERT_EQ(a[k].orbit.size(), b[k].orbit.size());
    for (std::size_t j = 0; j < a[k].orbit.size(); ++j) EXPECT_TRUE(a[k].orbit[j] == b[k].orbit[j]) << "attractor " << a[k].id;
  }
}

TEST(OrderedAttractorDiscovery, ParallelItemsGiveTheResultOfRunningThemInOrder) {
  const long n = 400;
  const Outcome seq = run_all(n, 1);
  EXPECT_EQ(seq.reruns, 0);
  // In order, each key is registered by its first item, with ids in order of first appearance.
  ASSERT_EQ(seq.attractors.size(), 6u);
  std::vector<long> first(6, -1);
  for (long i = 0; i < n; ++i)
    if (first[static_cast<std::size_t>(key_of(i))] < 0) first[static_cast<std::size_t>(key_of(i))] = i;
  for (const Attractor& a : seq.attractors) {
    const int key = static_cast<int>(a.orbit[0][0]);
    EXPECT_EQ(a.orbit[0][1], 1e-12 * static_cast<double>(first[static_cast<std::size_t>(key)]));
  }
  for (int t : {2, 3, 4}) {
    for (int repeat = 0; repeat < 5; ++repeat) {
      const Outcome par = run_all(n, t);
      EXPECT_EQ(par.id, seq.id) << "threads " << t;
      expect_identical(par.attractors, seq.attractors);
      std::vector<long> order(static_cast<std::size_t>(n));
      for (long i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
      EXPECT_EQ(par.commit_order, order);
    }
  }
}

TEST(OrderedAttractorDiscovery, KnownAttractorsKeepTheirIdsAndNewOnesFollow) {
  std::vector<Attractor> known = {keyed(3, -5), keyed(0, -7)};
  known[0].id = 4;
  known[1].id = 2;
  const Outcome a = run_all(50, 1, known), b = run_all(50, 4, known);
  EXPECT_EQ(a.id, b.id);
  expect_identical(a.attractors, b.attractors);
  ASSERT_GE(a.attractors.size(), 2u);
  EXPECT_EQ(a.attractors[0].id, 2);
  EXPECT_EQ(a.attractors[1].id, 4);
  for (std::size_t k = 2; k < a.attractors.size(); ++k) EXPECT_EQ(a.attractors[k].id, static_cast<int>(k) + 3);
  for (long i = 0; i < 50; ++i)
    if (key_of(i) == 3) {
      EXPECT_EQ(a.id[static_cast<std::size_t>(i)], 4);
    }
}

TEST(OrderedAttractorDiscovery, AnItemThatMissedAnEarlierItemsAttractorRunsAgain) {
  // Two threads of our own, so that the overlap does not depend on the machine: item 0 (which
  // finds key 5) waits until item 1 (key 5 too) has run without knowing it.
  OrderedAttractorDiscovery d(kTol, 2);
  std::atomic<bool> item1_ran{false};
  std::vector<int> runs(2, 0), id(2, 0);
  std::vector<std::size_t> known_at_run;
  std::mutex mu;
  auto run = [&](long item, AttractorRegistry& reg) {
    {
      std::lock_guard<std::mutex> lock(mu);
      ++runs[static_cast<std::size_t>(item)];
      if (item == 1) known_at_run.push_back(reg.snapshot().size());
    }
    if (item == 0)
      while (!item1_ran.load()) std::this_thread::yield();
    id[static_cast<std::size_t>(item)] = reg.add(keyed(5, item));
  };
  std::thread b([&] {
    d.process(1, [&](long item, AttractorRegistry& reg) {
      run(item, reg);
      if (item == 1) item1_ran = true;
    });
  });
  while (!item1_ran.load()) std::this_thread::yield();
  d.process(0, run);
  b.join();
  EXPECT_EQ(d.committed(), 2);
  EXPECT_EQ(d.reruns(), 1);
  EXPECT_EQ(runs, (std::vector<int>{1, 2}));
  EXPECT_EQ(known_at_run, (std::vector<std::size_t>{0, 1}));  // the second run saw item 0's attractor
  const std::vector<Attractor> atts = d.attractors();
  ASSERT_EQ(atts.size(), 1u);
  EXPECT_EQ(atts[0].orbit[0][1], 0.0);  // item 0's orbit, as in order
  EXPECT_EQ(id, (std::vector<int>{1, 1}));
}

TEST(OrderedAttractorDiscovery, AStoppedLoopCommitsAPrefix) {
  const long n = 200;
  std::atomic<bool> stop{false};
  OrderedAttractorDiscovery d(kTol, n);
  const long ran = parallel_for(n, {2, &stop}, [&](long i) {
    d.process(i, [&](long item, AttractorRegistry& reg) {
      if (item == 30) stop = true;
      // Later items wait for the flag, so that how many run does not depend on timing.
      while (item > 30 && !stop.load()) std::this_thread::yield();
      reg.add(keyed(key_of(item), item));
    });
  });
  EXPECT_EQ(d.committed(), ran);
  EXPECT_GE(ran, 31);
  EXPECT_LE(ran, 32);
}

}  // namespace
}  // namespace saunter::analysis
