// ReplayBuffer: sampling proportions (chi-square), importance weights, uniform mode, FIFO eviction and
// stale ids, checkpoints, and a concurrent actors-and-learner stress test.
#include "saunter/learn/replay_buffer.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/learn/seed_sequence.hpp"
#include "saunter/util/binary_codec.hpp"

namespace saunter::learn {
namespace {

constexpr int obs_dim = 3;
constexpr int action_dim = 2;

// k transitions whose every entry is derived from a tag (obs(0)), so a sampled column can be checked
// for belonging to one transition.
struct Transitions {
  Eigen::MatrixXf obs, action, next_obs;
  Eigen::RowVectorXf reward, discount;
};

Transitions make_transitions(const std::vector<float>& tags) {
  const auto k = static_cast<Eigen::Index>(tags.size());
  Transitions t;
  t.obs.resize(obs_dim, k);
  t.action.resize(action_dim, k);
  t.next_obs.resize(obs_dim, k);
  t.reward.resize(k);
  t.discount.resize(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const float v = tags[static_cast<std::size_t>(j)];
    t.obs.col(j) << v, -v, 0.5f * v;
    t.action.col(j) << 2.0f * v, 1.0f;
    t.next_obs.col(j) << v + 0.25f, -v, 3.0f;
    t.reward(j) = v - 1.0f;
    t.discount(j) = 0.99f;
  }
  return t;
}

// Whether column j of a batch is one whole transition made by make_transitions.
bool column_consistent(const ReplayBatch& b, Eigen::Index j) {
  const float v = b.obs(0, j);
  return b.obs(1, j) == -v && b.obs(2, j) == 0.5f * v && b.action(0, j) == 2.0f * v && b.action(1, j) == 1.0f &&
         b.next_obs(0, j) == v + 0.25f && b.next_obs(1, j) == -v && b.next_obs(2, j) == 3.0f &&
         b.reward(j) == v - 1.0f && b.discount(j) == 0.99f;
}

// Inserts transitions tagged first, first + 1, ... (the tag is the id when nothing else inserts).
void insert_tagged(ReplayBuffer& buf, int first, int count, const Eigen::RowVectorXd* td = nullptr) {
  std::vector<float> tags(static_cast<std::size_t>(count));
  for (int j = 0; j < count; ++j) tags[static_cast<std::size_t>(j)] = static_cast<float>(first + j);
  const Transitions t = make_transitions(tags);
  buf.insert(t.obs, t.action, t.reward, t.next_obs, t.discount, td);
}

ReplayOptions options(std::size_t capacity, bool prioritized = true, double alpha = 0.6) {
  ReplayOptions o;
  o.capacity = capacity;
  o.prioritized = prioritized;
  o.alpha = alpha;
  return o;
}

// Upper p = 1e-6 quantile of chi-square with df degrees of freedom (Wilson-Hilferty; accurate to a
// few percent for df >= 10, far tighter than the margin between a correct and a wrong sampler).
double chi_square_critical(int df) {
  const double z = 4.753424;  // standard normal upper 1e-6 quantile
  const double a = 2.0 / (9.0 * df);
  return df * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

// Draws `batches` batches and returns the chi-square statistic of the sampled ids' counts against
// the probabilities `expected` (indexed by id); also checks each column is a whole transition.
double chi_square_of_sampling(const ReplayBuffer& buf, const std::vector<double>& expected, int batches,
                              int batch_size, Rng& rng) {
  std::vector<double> counts(expected.size(), 0.0);
  ReplayBatch b;
  for (int k = 0; k < batches; ++k) {
    buf.sample(batch_size, 0.5, rng, b);
    for (Eigen::Index j = 0; j < batch_size; ++j) {
      const std::uint64_t id = b.ids[static_cast<std::size_t>(j)];
      EXPECT_LT(id, expected.size());
      if (id >= expected.size()) return std::numeric_limits<double>::infinity();
      EXPECT_EQ(b.obs(0, j), static_cast<float>(id));
      EXPECT_TRUE(column_consistent(b, j));
      counts[id] += 1.0;
    }
  }
  const double n = static_cast<double>(batches) * batch_size;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const double e = n * expected[i];
    chi2 += (counts[i] - e) * (counts[i] - e) / e;
  }
  return chi2;
}

std::vector<double> proportional(const Eigen::RowVectorXd& td, double alpha, double epsilon) {
  std::vector<double> p(static_cast<std::size_t>(td.size()));
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    sum += p[i] = std::pow(std::abs(td(static_cast<Eigen::Index>(i))) + epsilon, alpha);
  for (auto& v : p) v /= sum;
  return p;
}

TEST(ReplayBuffer, OptionsAndArgumentsAreValidatedByName) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message([] { options(0).validate(); }).find("capacity"), std::string::npos);
  EXPECT_NE(message([] { options(10, true, -0.1).validate(); }).find("alpha"), std::string::npos);
  EXPECT_NE(message([] { options(10, true, 1.5).validate(); }).find("alpha"), std::string::npos);
  EXPECT_NE(message([] { options(10, true, std::nan("")).validate(); }).find("alpha"), std::string::npos);
  EXPECT_NE(message([] {
              ReplayOptions o = options(10);
              o.epsilon = 0.0;
              o.validate();
            }).find("epsilon"),
            std::string::npos);
  EXPECT_NO_THROW(ReplayOptions{}.validate());
  EXPECT_NE(message([] { ReplayBuffer(0, 1, options(4)); }).find("obs_dim"), std::string::npos);
  EXPECT_NE(message([] { ReplayBuffer(2, 0, options(4)); }).find("action_dim"), std::string::npos);

  ReplayBuffer buf(obs_dim, action_dim, options(8));
  Transitions t = make_transitions({1, 2});
  EXPECT_NE(message([&] { buf.insert(t.obs, t.obs, t.reward, t.next_obs, t.discount); }).find("action"),
            std::string::npos);
  const Eigen::RowVectorXd td3 = Eigen::RowVectorXd::Ones(3);
  EXPECT_NE(message([&] { buf.insert(t.obs, t.action, t.reward, t.next_obs, t.discount, &td3); }).find("td_errors"),
            std::string::npos);
  t.next_obs(1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(message([&] { buf.insert(t.obs, t.action, t.reward, t.next_obs, t.discount); }).find("next_obs"),
            std::string::npos);
  t = make_transitions({1, 2});
  t.discount(0) = 1.5f;
  EXPECT_NE(message([&] { buf.insert(t.obs, t.action, t.reward, t.next_obs, t.discount); }).find("discount"),
            std::string::npos);
  EXPECT_EQ(buf.inserted(), 0u);  // nothing inserted by the rejected calls

  insert_tagged(buf, 0, 2);
  Rng rng(1);
  ReplayBatch b;
  EXPECT_THROW(buf.sample(0, 0.5, rng, b), std::invalid_argument);
  EXPECT_THROW(buf.sample(4, 1.5, rng, b), std::invalid_argument);
  EXPECT_THROW(buf.update_priorities({0, 1}, Eigen::RowVectorXd::Ones(1)), std::invalid_argument);
  EXPECT_THROW(buf.update_priorities({0}, Eigen::RowVectorXd::Constant(1, std::nan(""))), std::invalid_argument);
  EXPECT_EQ(buf.priority(0), 1.0);
}

TEST(ReplayBuffer, SamplingEmptyBufferIsAProgrammingError) {
  ReplayBuffer buf(obs_dim, action_dim, options(4));
  Rng rng(1);
  ReplayBatch b;
  EXPECT_EQ(buf.size(), 0u);
#ifdef NDEBUG
  EXPECT_THROW(buf.sample(2, 0.5, rng, b), std::logic_error);
#else
  EXPECT_DEATH(buf.sample(2, 0.5, rng, b), "empty");
#endif
}

TEST(ReplayBuffer, SamplingProportionsFollowPriorityToTheAlpha) {
  const int n = 40;
  ReplayOptions opt = options(n, true, 0.6);
  ReplayBuffer buf(obs_dim, action_dim, opt);
  Eigen::RowVectorXd td(n);
  for (int i = 0; i < n; ++i)  // mixed signs: only |delta| may matter
    td(i) = (i % 2 ? -1.0 : 1.0) * (0.05 + 0.05 * i + 0.5 * (i % 5));
  insert_tagged(buf, 0, n, &td);
  Rng rng(12345);
  const double critical = chi_square_critical(n - 1);
  const double chi2 = chi_square_of_sampling(buf, proportional(td, opt.alpha, opt.epsilon), 2000, 32, rng);
  EXPECT_LT(chi2, critical) << "sampling does not follow p^alpha";

  // New priorities from the learner change the proportions accordingly; odd batch size on purpose.
  Eigen::RowVectorXd td2(n);
  std::vector<std::uint64_t> ids(n);
  for (int i = 0; i < n; ++i) {
    ids[static_cast<std::size_t>(i)] = static_cast<std::uint64_t>(n - 1 - i);  // any order
    td2(i) = 0.1 + 0.2 * ((i * 7) % 11);
  }
  buf.update_priorities(ids, td2);
  Eigen::RowVectorXd td2_by_id(n);
  for (int i = 0; i < n; ++i) td2_by_id(n - 1 - i) = td2(i);
  const double chi2b = chi_square_of_sampling(buf, proportional(td2_by_id, opt.alpha, opt.epsilon), 2000, 33, rng);
  EXPECT_LT(chi2b, critical) << "sampling does not follow updated priorities";
  EXPECT_EQ(buf.check_invariants(), "");
}

TEST(ReplayBuffer, AlphaOneIsProportionalAndAlphaZeroUniform) {
  const int n = 20;
  Eigen::RowVectorXd td(n);
  for (int i = 0; i < n; ++i) td(i) = 0.2 + 0.3 * i;
  for (const double alpha : {0.0, 1.0}) {
    SCOPED_TRACE(alpha);
    ReplayBuffer buf(obs_dim, action_dim, options(n, true, alpha));
    insert_tagged(buf, 0, n, &td);
    Rng rng(77);
    const double chi2 = chi_square_of_sampling(buf, proportional(td, alpha, 1e-6), 1000, 32, rng);
    EXPECT_LT(chi2, chi_square_critical(n - 1));
  }
}

TEST(ReplayBuffer, NewTransitionsGetTheCurrentMaxPriority) {
  const ReplayOptions opt = options(6, true, 0.5);
  ReplayBuffer buf(obs_dim, action_dim, opt);
  insert_tagged(buf, 0, 1);
  EXPECT_EQ(buf.priority(0), 1.0);  // empty buffer: priority 1
  const Eigen::RowVectorXd td = (Eigen::RowVectorXd(3) << 0.5, -8.0, 2.0).finished();
  insert_tagged(buf, 1, 3, &td);
  const double top = std::pow(8.0 + opt.epsilon, opt.alpha);
  EXPECT_DOUBLE_EQ(*buf.priority(2), top);
  EXPECT_DOUBLE_EQ(*buf.priority(1), std::pow(0.5 + opt.epsilon, opt.alpha));
  insert_tagged(buf, 4, 1);
  EXPECT_EQ(buf.priority(4), buf.priority(2));
  // The maximum follows the stored priorities down after the learner lowers them.
  buf.update_priorities({2, 4}, Eigen::RowVectorXd::Constant(2, 0.1));
  insert_tagged(buf, 5, 1);
  EXPECT_DOUBLE_EQ(*buf.priority(5), std::pow(2.0 + opt.epsilon, opt.alpha));
  EXPECT_FALSE(buf.priority(6).has_value());  // not inserted yet
}

TEST(ReplayBuffer, ImportanceWeightsFollowTheFormula) {
  const int n = 25;
  const ReplayOptions opt = options(n, true, 0.7);
  ReplayBuffer buf(obs_dim, action_dim, opt);
  Rng data_rng(5);
  std::uniform_real_distribution<double> u(0.01, 3.0);
  Eigen::RowVectorXd td(n);
  for (int i = 0; i < n; ++i) td(i) = u(data_rng);
  insert_tagged(buf, 0, n, &td);
  const std::vector<double> prob = proportional(td, opt.alpha, opt.epsilon);
  Rng rng(6);
  ReplayBatch b;
  for (const double beta : {0.0, 0.4, 1.0}) {
    for (int k = 0; k < 50; ++k) {
      buf.sample(16, beta, rng, b);
      std::vector<double> w(16);
      for (std::size_t j = 0; j < 16; ++j) w[j] = std::pow(n * prob[b.ids[j]], -beta);
      const double w_max = *std::max_element(w.begin(), w.end());
      for (std::size_t j = 0; j < 16; ++j)
        ASSERT_NEAR(b.weight(static_cast<Eigen::Index>(j)), w[j] / w_max, 1e-6) << "beta " << beta;
      ASSERT_EQ(b.weight.maxCoeff(), 1.0f);
    }
  }
}

TEST(ReplayBuffer, UniformModeSamplesUniformlyWithUnitWeights) {
  const int n = 30;
  ReplayBuffer buf(obs_dim, action_dim, options(n, false));
  Eigen::RowVectorXd td(n);
  for (int i = 0; i < n; ++i) td(i) = std::pow(2.0, i % 10);  // very unequal priorities, ignored
  insert_tagged(buf, 0, n, &td);
  Rng rng(2);
  const double chi2 = chi_square_of_sampling(buf, std::vector<double>(n, 1.0 / n), 2000, 32, rng);
  EXPECT_LT(chi2, chi_square_critical(n - 1));
  ReplayBatch b;
  buf.sample(64, 0.7, rng, b);
  EXPECT_TRUE((b.weight.array() == 1.0f).all());
}

TEST(ReplayBuffer, FifoEvictionForgetsTheOldestAndIgnoresStaleIds) {
  ReplayBuffer buf(obs_dim, action_dim, options(5));
  insert_tagged(buf, 0, 3);
  insert_tagged(buf, 3, 3);  // wraps within the batch
  insert_tagged(buf, 6, 2);
  EXPECT_EQ(buf.size(), 5u);
  EXPECT_EQ(buf.inserted(), 8u);
  for (std::uint64_t id = 0; id < 3; ++id) EXPECT_FALSE(buf.priority(id).has_value()) << id;
  for (std::uint64_t id = 3; id < 8; ++id) EXPECT_TRUE(buf.priority(id).has_value()) << id;

  Rng rng(8);
  ReplayBatch b;
  for (int k = 0; k < 200; ++k) {
    buf.sample(8, 0.5, rng, b);
    for (Eigen::Index j = 0; j < 8; ++j) {
      const std::uint64_t id = b.ids[static_cast<std::size_t>(j)];
      ASSERT_GE(id, 3u);
      ASSERT_LT(id, 8u);
      ASSERT_EQ(b.obs(0, j), static_cast<float>(id));  // the id names the data in its slot
      ASSERT_TRUE(column_consistent(b, j));
    }
  }

  // A learner's update for ids sampled before they were evicted must not touch their slots' new owners.
  const double before5 = *buf.priority(5);
  const double before6 = *buf.priority(6);
  buf.update_priorities({0, 1, 2, 3}, (Eigen::RowVectorXd(4) << 100.0, 100.0, 100.0, 7.0).finished());
  EXPECT_EQ(*buf.priority(5), before5);  // slot 0 (id 0 and id 5)
  EXPECT_EQ(*buf.priority(6), before6);  // slot 1 (id 1 and id 6)
  EXPECT_DOUBLE_EQ(*buf.priority(3), std::pow(7.0 + 1e-6, 0.6));
  EXPECT_EQ(buf.check_invariants(), "");

  // A single batch longer than the capacity keeps its last `capacity` columns.
  ReplayBuffer small(obs_dim, action_dim, options(4));
  Eigen::RowVectorXd td(10);
  for (int i = 0; i < 10; ++i) td(i) = i;
  insert_tagged(small, 0, 10, &td);
  EXPECT_EQ(small.size(), 4u);
  EXPECT_EQ(small.inserted(), 10u);
  EXPECT_FALSE(small.priority(5).has_value());
  for (std::uint64_t id = 6; id < 10; ++id)
    EXPECT_DOUBLE_EQ(*small.priority(id), std::pow(static_cast<double>(id) + 1e-6, 0.6));
  for (int k = 0; k < 50; ++k) {
    small.sample(4, 1.0, rng, b);
    for (Eigen::Index j = 0; j < 4; ++j) ASSERT_EQ(b.obs(0, j), static_cast<float>(b.ids[static_cast<std::size_t>(j)]));
  }
  EXPECT_EQ(small.check_invariants(), "");
}

TEST(ReplayBuffer, SampleReusesTheBatchStorage) {
  ReplayBuffer buf(obs_dim, action_dim, options(10));
  insert_tagged(buf, 0, 10);
  Rng rng(4);
  ReplayBatch b;
  buf.sample(16, 0.5, rng, b);
  const float* obs = b.obs.data();
  const float* weight = b.weight.data();
  const std::uint64_t* ids = b.ids.data();
  buf.sample(16, 0.5, rng, b);
  EXPECT_EQ(b.obs.data(), obs);
  EXPECT_EQ(b.weight.data(), weight);
  EXPECT_EQ(b.ids.data(), ids);
}

ReplayBuffer filled_buffer(bool prioritized) {
  ReplayBuffer buf(obs_dim, action_dim, options(30, prioritized, 0.6));
  Rng rng(11);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (int k = 0; k < 9; ++k) {  // 45 transitions: wrapped
    Eigen::RowVectorXd td(5);
    for (int j = 0; j < 5; ++j) td(j) = u(rng);
    insert_tagged(buf, 5 * k, 5, k % 3 ? &td : nullptr);
  }
  buf.update_priorities({20, 44, 3}, (Eigen::RowVectorXd(3) << 0.3, 5.0, 9.0).finished());
  return buf;
}

TEST(ReplayBuffer, CheckpointRoundTripIsBitIdentical) {
  for (const bool prioritized : {true, false}) {
    SCOPED_TRACE(prioritized);
    const ReplayBuffer buf = filled_buffer(prioritized);
    std::stringstream first;
    buf.save(first);
    const std::string bytes = first.str();
    first << "trailing";  // the loader must stop at the end of the checkpoint
    ReplayBuffer loaded = ReplayBuffer::load(first);
    EXPECT_EQ(static_cast<std::size_t>(first.tellg()), bytes.size());
    std::stringstream second;
    loaded.save(second);
    EXPECT_EQ(second.str(), bytes);
    EXPECT_EQ(loaded.size(), buf.size());
    EXPECT_EQ(loaded.inserted(), buf.inserted());
    EXPECT_EQ(loaded.options().prioritized, prioritized);
    EXPECT_EQ(loaded.check_invariants(), "");
    for (std::uint64_t id = 0; id < buf.inserted() + 2; ++id) EXPECT_EQ(loaded.priority(id), buf.priority(id));

    Rng rng_a(2024), rng_b(2024);
    ReplayBatch a, b;
    for (int k = 0; k < 20; ++k) {
      buf.sample(12, 0.6, rng_a, a);
      loaded.sample(12, 0.6, rng_b, b);
      ASSERT_EQ(a.ids, b.ids);
      ASSERT_EQ(a.obs, b.obs);
      ASSERT_EQ(a.action, b.action);
      ASSERT_EQ(a.next_obs, b.next_obs);
      ASSERT_EQ(a.reward, b.reward);
      ASSERT_EQ(a.discount, b.discount);
      ASSERT_EQ(a.weight, b.weight);
    }
    // New transitions after the round trip get the saved maximum priority.
    double max_priority = 0.0;
    for (std::uint64_t id = buf.inserted() - buf.size(); id < buf.inserted(); ++id)
      max_priority = std::max(max_priority, *buf.priority(id));
    EXPECT_DOUBLE_EQ(max_priority, std::pow(5.0 + 1e-6, 0.6));  // id 44's update; id 3's was stale
    insert_tagged(loaded, 100, 1);
    EXPECT_EQ(loaded.priority(buf.inserted()), max_priority);
  }
}

// Found by fuzzing (fuzz/training_checkpoint.cpp): a header with a valid checksum but a capacity of
// 2^34 made a resumed trainer allocate 128 GB. A resumed buffer must be the run's own size.
TEST(ReplayBuffer, AHeaderOfAnotherSizeIsRefusedBeforeItsCapacityIsAllocated) {
  const ReplayBuffer buf = filled_buffer(true);
  std::stringstream ss;
  buf.save(ss);
  std::string bytes = ss.str();
  // Section RPLY: tag[4], u64 length, u64 checksum of (tag, length, payload), then the payload:
  // i32 obs_dim, i32 action_dim, u64 capacity, ...
  ASSERT_EQ(bytes.substr(0, 4), "RPLY");
  std::uint64_t len = 0;
  std::memcpy(&len, &bytes[4], 8);
  const std::uint64_t huge = std::uint64_t{1} << 34;
  std::memcpy(&bytes[20 + 8], &huge, 8);
  std::uint64_t sum = fnv1a64(&bytes[0], 12);
  sum = fnv1a64(&bytes[20], static_cast<std::size_t>(len), sum);
  std::memcpy(&bytes[12], &sum, 8);

  std::istringstream is(bytes);
  try {
    (void)ReplayBuffer::load(is, &buf);
    ADD_FAILURE() << "a header with capacity 2^34 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("capacity 17179869184, this run's 30"), std::string::npos) << e.what();
  }
  // The same checks pass the buffer's own checkpoint.
  std::istringstream own(ss.str());
  EXPECT_EQ(ReplayBuffer::load(own, &buf).check_invariants(), "");
  const ReplayBuffer other(obs_dim + 1, action_dim, options(30, true, 0.6));
  std::istringstream again(ss.str());
  EXPECT_THROW((void)ReplayBuffer::load(again, &other), std::invalid_argument);
}

TEST(ReplayBuffer, TruncatedOrCorruptCheckpointIsRejected) {
  const ReplayBuffer buf = filled_buffer(true);
  std::stringstream ss;
  buf.save(ss);
  const std::string bytes = ss.str();
  for (std::size_t len = 0; len < bytes.size(); ++len) {
    std::istringstream cut(bytes.substr(0, len));
    try {
      (void)ReplayBuffer::load(cut);
      ADD_FAILURE() << "a checkpoint cut to " << len << " of " << bytes.size() << " bytes was accepted";
    } catch (const std::invalid_argument& e) {
      ASSERT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
  }
  auto load_error = [](std::string s) {
    std::istringstream is(s);
    try {
      (void)ReplayBuffer::load(is);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string bad = bytes;
  bad[0] = 'X';
  EXPECT_EQ(load_error(bad), "expected section 'RPLY', found 'XPLY' (corrupt, or written by something else)");
  bad = bytes;
  bad[30] = static_cast<char>(bad[30] ^ 0x10);
  EXPECT_EQ(load_error(bad), "section 'RPLY' is corrupt (checksum mismatch)");
  for (const std::size_t at : {bytes.size() / 2, bytes.size() - 9}) {  // data, priorities
    bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    EXPECT_EQ(load_error(bad), "section 'RPLD' is corrupt (checksum mismatch)") << "byte " << at;
  }
  // Every single-bit flip anywhere is refused.
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    bad = bytes;
    bad[at] = static_cast<char>(bad[at] ^ (1 << (at % 8)));
    ASSERT_NE(load_error(bad), "accepted") << "byte " << at;
  }
}

TEST(ReplayBuffer, ConcurrentActorsAndLearnerKeepItConsistent) {
  const std::size_t capacity = 300;
  ReplayBuffer buf(obs_dim, action_dim, options(capacity, true, 0.6));
  const int actors = 4, batches_per_actor = 400, batch = 3;
  std::atomic<bool> go{false};
  std::atomic<int> actors_done{0};
  std::atomic<long> bad_ids{0}, torn_columns{0}, bad_batches{0}, samples{0}, samples_while_inserting{0};

  std::vector<std::thread> threads;
  for (int a = 0; a < actors; ++a) {
    threads.emplace_back([&, a] {
      Rng rng(derive_seed(42, static_cast<std::uint64_t>(a)));
      std::uniform_real_distribution<double> u(-3.0, 3.0);
      Eigen::RowVectorXd td(batch);
      while (!go.load()) std::this_thread::yield();
      for (int k = 0; k < batches_per_actor; ++k) {
        // Keep pace with the learner, so that sampling and inserting really interleave on any load.
        while (samples.load() < k / 2) std::this_thread::yield();
        std::vector<float> tags(batch);
        for (int j = 0; j < batch; ++j)
          tags[static_cast<std::size_t>(j)] = static_cast<float>(a * 100000 + k * batch + j);
        const Transitions t = make_transitions(tags);
        for (int j = 0; j < batch; ++j) td(j) = u(rng);
        buf.insert(t.obs, t.action, t.reward, t.next_obs, t.discount, k % 4 ? &td : nullptr);
      }
      ++actors_done;
    });
  }
  threads.emplace_back([&] {  // the learner
    Rng rng(derive_seed(42, 1000));
    std::uniform_real_distribution<double> u(0.0, 2.0);
    ReplayBatch b;
    Eigen::RowVectorXd td;
    int iteration = 0;
    go = true;
    while (actors_done.load() < actors || iteration < 200) {
      const bool inserting = actors_done.load() < actors;
      if (buf.size() == 0) {
        std::this_thread::yield();
        continue;
      }
      const std::uint64_t before = buf.inserted();
      buf.sample(16, 0.4, rng, b);
      const std::uint64_t after = buf.inserted();
      for (Eigen::Index j = 0; j < 16; ++j) {
        const std::uint64_t id = b.ids[static_cast<std::size_t>(j)];
        // Live when sampled: below the count after sampling and within capacity of the count before.
        if (!(id < after && id + capacity >= before)) ++bad_ids;
        if (!column_consistent(b, j)) ++torn_columns;
      }
      if (!(b.weight.maxCoeff() == 1.0f && b.weight.minCoeff() > 0.0f)) ++bad_batches;
      td.resize(16);
      for (Eigen::Index j = 0; j < 16; ++j) td(j) = u(rng);
      buf.update_priorities(b.ids, td);
      if (++iteration % 100 == 0) {  // a checkpoint while actors insert
        std::stringstream ss;
        buf.save(ss);
        if (!ReplayBuffer::load(ss).check_invariants().empty()) ++bad_batches;
      }
      ++samples;
      if (inserting) ++samples_while_inserting;
    }
  });
  for (auto& t : threads) t.join();

  EXPECT_EQ(bad_ids.load(), 0);
  EXPECT_EQ(torn_columns.load(), 0);
  EXPECT_EQ(bad_batches.load(), 0);
  EXPECT_GE(samples.load(), 200);
  EXPECT_GE(samples_while_inserting.load(), batches_per_actor / 2 - 1);
  const std::uint64_t total = static_cast<std::uint64_t>(actors) * batches_per_actor * batch;
  EXPECT_EQ(buf.inserted(), total);
  EXPECT_EQ(buf.size(), std::min<std::uint64_t>(total, capacity));
  EXPECT_EQ(buf.check_invariants(), "");
  for (std::uint64_t id = total - capacity; id < total; ++id) {
    const std::optional<double> p = buf.priority(id);
    ASSERT_TRUE(p.has_value()) << id;
    ASSERT_TRUE(std::isfinite(*p) && *p > 0.0) << id;
  }
  EXPECT_FALSE(buf.priority(total - capacity - 1).has_value());
}

}  // namespace
}  // namespace saunter::learn
