// The trainer: lock-step runs are bit-identical for a seed (DDPG and Ape-X), a resumed run equals
// the uninterrupted one, bad checkpoints are refused, the stop flag, threaded Ape-X within its
// sample-to-insert limit, the noise allocations, option checks, and the n-step transitions of an
// interaction unit. Small networks, a small replay and a trivial evaluator (computed from the
// actor's outputs on fixed inputs, so nothing depends on the evaluation set) keep each test fast.
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <utility>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/util/message_channel.hpp"
#include "saunter/util/option_error.hpp"

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/learn/interaction_unit.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/step_map.hpp"
#include "learn/learn_fixtures.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using learn::EvaluationScore;
using learn::LogRow;
using learn::Mlp;
using learn::NoiseKind;
using learn::NoiseOptions;
using learn::Trainer;
using learn::TrainerOptions;
using learn::TrainingResult;

const ModelPtr& model() { return test::arc_foot_model(); }
const std::vector<learn::StartAnchor>& anchors() { return test::passive_anchors(); }

learn::WalkingEnvOptions env_options(int max_steps = 30) { return test::short_episode_env_options(max_steps); }

learn::EnvFactory env_factory(int max_steps = 30) {
  return [max_steps](int) { return learn::WalkingEnv(model(), anchors(), {}, env_options(max_steps)); };
}

TrainerOptions ddpg_options(long max_updates) {
  TrainerOptions o;
  o.ddpg.actor_hidden = {16, 16};
  o.ddpg.critic_hidden = {16, 16};
  o.replay.capacity = 5000;
  o.units = learn::unit_allocation("ddpg");
  o.batch_size = 32;
  o.gamma = 0.95;
  o.n_step = 3;  // a pending window of up to two steps lives across collect() calls and checkpoints
  o.warmup = 64;
  o.max_seconds = 0.0;
  o.max_updates = max_updates;
  o.eval_every = 50;
  o.seed = 7;
  return o;
}

TrainerOptions apex_options(long max_updates) {
  TrainerOptions o = ddpg_options(max_updates);
  o.units = learn::unit_allocation("apex-4");
  o.ddpg.actor_layer_norm = true;
  o.unit_priorities = true;
  o.unit_batch = 8;
  o.sync_every = 16;
  o.updates_per_insert = 0.25;
  return o;
}

// success: the share of positive actions on 64 fixed normalised observations; walked: the share
// above -0.001; converged: the share of |action| < 0.01. Deterministic in the actor alone.
learn::Evaluator score_by_outputs() {
  auto inputs = std::make_shared<learn::Matrix>(4, 64);
  learn::Rng rng(12345);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (Eigen::Index j = 0; j < inputs->cols(); ++j)
    for (Eigen::Index i = 0; i < inputs->rows(); ++i) (*inputs)(i, j) = u(rng);
  auto ws = std::make_shared<learn::MlpWorkspace>();
  return [inputs, ws](const Mlp& actor) {
    const learn::Matrix& y = actor.forward(*inputs, *ws);
    EvaluationScore s;
    const double n = static_cast<double>(y.size());
    s.success = static_cast<double>((y.array() > 0.0f).count()) / n;
    s.walked = static_cast<double>((y.array() > -0.001f).count()) / n;
    s.converged = static_cast<double>((y.array().abs() < 0.01f).count()) / n;
    return s;
  };
}

bool same_bits(const learn::Vector& a, const learn::Vector& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * static_cast<std::size_t>(a.size())) == 0;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// Everything of a row but its wall time, bit for bit (NaN mean returns compare equal).
void expect_same_row(const LogRow& a, const LogRow& b, const std::string& what) {
  EXPECT_EQ(a.env_steps, b.env_steps) << what;
  EXPECT_EQ(a.updates, b.updates) << what;
  EXPECT_EQ(a.episodes, b.episodes) << what;
  EXPECT_TRUE(same_bits(a.mean_return, b.mean_return)) << what << ": " << a.mean_return << " vs " << b.mean_return;
  EXPECT_TRUE(same_bits(a.fall_rate, b.fall_rate)) << what;
  EXPECT_TRUE(same_bits(a.score.success, b.score.success)) << what;
  EXPECT_TRUE(same_bits(a.score.walked, b.score.walked)) << what;
  EXPECT_TRUE(same_bits(a.score.converged, b.score.converged)) << what;
  EXPECT_TRUE(same_bits(a.critic_loss, b.critic_loss)) << what << ": " << a.critic_loss << " vs " << b.critic_loss;
  EXPECT_TRUE(same_bits(a.mean_q, b.mean_q)) << what;
  EXPECT_TRUE(same_bits(a.param_sigma, b.param_sigma)) << what;
}

void expect_same_log(const std::vector<LogRow>& a, const std::vector<LogRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) expect_same_row(a[i], b[i], "row " + std::to_string(i));
}

void expect_same_state(const Trainer& a, const Trainer& b) {
  EXPECT_EQ(a.learner().updates(), b.learner().updates());
  EXPECT_EQ(a.env_steps(), b.env_steps());
  EXPECT_EQ(a.replay().inserted(), b.replay().inserted());
  EXPECT_TRUE(same_bits(a.learner().actor().parameters(), b.learner().actor().parameters()));
  EXPECT_TRUE(same_bits(a.learner().critic().parameters(), b.learner().critic().parameters()));
  EXPECT_TRUE(same_bits(a.learner().networks().target_actor.parameters(), b.learner().networks().target_actor.parameters()));
  EXPECT_TRUE(same_bits(a.learner().networks().target_critic.parameters(), b.learner().networks().target_critic.parameters()));
}

// A temporary file, removed at the end of the test.
struct TempFile {
  explicit TempFile(const std::string& name)
      : path(fs::temp_directory_path() / ("saunter_trainer_test_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove(path);
  }
  ~TempFile() { fs::remove(path); }
  fs::path path;
};

// ---- lock-step determinism -----------------------------------------------------------------------

void expect_lockstep_is_bit_identical(const TrainerOptions& opt) {
  Trainer a(opt, env_factory());
  const TrainingResult ra = a.run(score_by_outputs());
  Trainer b(opt, env_factory());
  const TrainingResult rb = b.run(score_by_outputs());
  EXPECT_EQ(a.learner().updates(), opt.max_updates);
  EXPECT_EQ(ra.stop_reason, "update budget spent");
  EXPECT_FALSE(ra.interrupted);
  ASSERT_EQ(ra.log.size(), static_cast<std::size_t>(opt.max_updates / opt.eval_every));
  EXPECT_GT(ra.log.back().episodes, 0);
  EXPECT_GT(a.env_steps(), opt.warmup);
  expect_same_state(a, b);
  expect_same_log(ra.log, rb.log);
  EXPECT_TRUE(same_bits(ra.best_actor.parameters(), rb.best_actor.parameters()));
  EXPECT_EQ(ra.best_updates, rb.best_updates);

  // Another seed: other initial networks, other episodes.
  TrainerOptions other = opt;
  other.seed = opt.seed + 1;
  Trainer c(other, env_factory());
  c.run(score_by_outputs());
  EXPECT_FALSE(same_bits(a.learner().actor().parameters(), c.learner().actor().parameters()));
  EXPECT_FALSE(same_bits(a.learner().critic().parameters(), c.learner().critic().parameters()));
}

TEST(TrainerLockstep, DdpgIsBitIdenticalForASeed) {
  const TrainerOptions opt = ddpg_options(300);
  expect_lockstep_is_bit_identical(opt);
  // DDPG: one update per inserted transition once the warm-up is in; at n = 1 one transition per
  // step, at n = 3 up to two steps may be pending in the unit.
  for (const int n : {1, 3}) {
    TrainerOptions o = opt;
    o.n_step = n;
    Trainer t(o, env_factory());
    t.run(score_by_outputs());
    EXPECT_EQ(static_cast<long>(t.replay().inserted()), o.warmup - 1 + o.max_updates) << n;
    EXPECT_GE(t.env_steps(), static_cast<long>(t.replay().inserted())) << n;
    EXPECT_LE(t.env_steps(), static_cast<long>(t.replay().inserted()) + n - 1) << n;
    EXPECT_EQ(t.replay().check_invariants(), "");
  }
}

TEST(TrainerLockstep, ApexIsBitIdenticalForASeed) {
  const TrainerOptions opt = apex_options(200);
  expect_lockstep_is_bit_identical(opt);
}

// The units of a round walk together on lanes (the default): the run is the same for every lane
// count above 1. (Against the scalar path it differs by the lanes' rounding, which the float
// observations hide over a short run and training amplifies over a long one: unit_lanes_test.cpp.)
TEST(TrainerLockstep, ApexIsTheSameRunForEveryUnitLaneCountAboveOne) {
  if (simd_lane_width() == 0) GTEST_SKIP() << "no SIMD lanes on this processor";
  TrainerOptions opt = apex_options(200);
  Trainer a(opt, env_factory());
  const TrainingResult ra = a.run(score_by_outputs());
  opt.unit_lanes = allowed_lane_counts().back();
  Trainer b(opt, env_factory());
  const TrainingResult rb = b.run(score_by_outputs());
  EXPECT_EQ(a.env_steps(), b.env_steps());
  expect_same_state(a, b);
  expect_same_log(ra.log, rb.log);
}

TEST(TrainerLockstep, TheParameterNoiseUnitAdaptsItsScaleOverItsEpisodes) {
  TrainerOptions opt = apex_options(400);
  opt.eval_every = 100;
  ASSERT_EQ(opt.units[3].kind, NoiseKind::parameter);
  Trainer t(opt, env_factory(20));
  const TrainingResult r = t.run(score_by_outputs());
  ASSERT_FALSE(r.log.empty());
  EXPECT_GT(r.log.back().episodes, 4 * static_cast<long>(opt.units.size()));
  EXPECT_GT(r.log.back().param_sigma, 0.0);
  EXPECT_NE(r.log.back().param_sigma, opt.units[3].param_initial);
}

// ---- resume --------------------------------------------------------------------------------------

void expect_resume_equals_uninterrupted(const TrainerOptions& opt_n2, long n1, const std::string& name) {
  ASSERT_EQ(n1 % opt_n2.eval_every, 0);
  ASSERT_LT(n1, opt_n2.max_updates);
  const std::string identity = "trainer-test " + name;

  Trainer a(opt_n2, env_factory());
  a.set_identity(identity);
  const TrainingResult ra = a.run(score_by_outputs());
  ASSERT_EQ(a.learner().updates(), opt_n2.max_updates);

  TempFile ckpt(name + ".ckpt");
  TrainerOptions opt_n1 = opt_n2;
  opt_n1.max_updates = n1;
  {
    Trainer b(opt_n1, env_factory());
    b.set_identity(identity);
    b.set_checkpoint(ckpt.path);
    const TrainingResult rb = b.run(score_by_outputs());
    ASSERT_EQ(b.learner().updates(), n1);
    ASSERT_TRUE(fs::exists(ckpt.path));
    // The first segment's rows are the uninterrupted run's first rows.
    ASSERT_LE(rb.log.size(), ra.log.size());
    for (std::size_t i = 0; i < rb.log.size(); ++i) expect_same_row(rb.log[i], ra.log[i], "segment row " + std::to_string(i));
  }

  Trainer c(opt_n2, env_factory());
  c.set_identity(identity);
  c.resume(ckpt.path);
  EXPECT_EQ(c.learner().updates(), n1);
  const TrainingResult rc = c.run(score_by_outputs());
  EXPECT_EQ(rc.stop_reason, "update budget spent");
  expect_same_state(a, c);
  expect_same_log(ra.log, rc.log);
  EXPECT_TRUE(same_bits(ra.best_actor.parameters(), rc.best_actor.parameters()));
  EXPECT_EQ(ra.best_updates, rc.best_updates);
  EXPECT_EQ(c.replay().check_invariants(), "");
  // The wall time of the resumed segment continues that of the first.
  for (std::size_t i = 1; i < rc.log.size(); ++i) EXPECT_GE(rc.log[i].wall_time, rc.log[i - 1].wall_time) << i;
}

TEST(TrainerResume, DdpgEqualsUninterrupted) { expect_resume_equals_uninterrupted(ddpg_options(250), 100, "ddpg"); }

TEST(TrainerResume, ApexLockstepEqualsUninterrupted) {
  expect_resume_equals_uninterrupted(apex_options(200), 100, "apex");
}

// A checkpoint taken every checkpoint_every updates during the run (not only at its end) resumes it
// exactly too: writing it does not disturb the run, and it holds the state at its update count.
TEST(TrainerResume, APeriodicCheckpointResumesLikeTheUninterruptedRun) {
  TrainerOptions opt = apex_options(200);
  opt.checkpoint_every = 50;
  const std::string identity = "trainer-test periodic";
  TempFile ckpt("periodic.ckpt"), kept("periodic_at_100.ckpt");
  Trainer a(opt, env_factory());
  a.set_identity(identity);
  a.set_checkpoint(ckpt.path);
  // Each row is reported before that update's checkpoint is written: at 150 the file is that of 100.
  const TrainingResult ra = a.run(score_by_outputs(), [&](const LogRow& row) {
    if (row.updates == 150) fs::copy_file(ckpt.path, kept.path);
  });
  ASSERT_TRUE(fs::exists(kept.path));
  // Without checkpoints, the same run.
  TrainerOptions plain = opt;
  plain.checkpoint_every = 0;
  Trainer p(plain, env_factory());
  const TrainingResult rp = p.run(score_by_outputs());
  expect_same_state(a, p);
  expect_same_log(ra.log, rp.log);

  Trainer c(opt, env_factory());
  c.set_identity(identity);
  c.resume(kept.path);
  EXPECT_EQ(c.learner().updates(), 100);
  ASSERT_EQ(c.result().log.size(), 2u);
  const TrainingResult rc = c.run(score_by_outputs());
  expect_same_state(a, c);
  expect_same_log(ra.log, rc.log);
}

// ---- across processes ----------------------------------------------------------------------------

// The processes of a job as threads: an in-process MessageChannel over one queue per (source,
// destination) pair, so the trainer's protocol runs here (and under the sanitizers) without MPI.
class Loopback {
 public:
  explicit Loopback(int n) : n_(n), queues_(static_cast<std::size_t>(n * n)) {
    for (auto& q : queues_) q = std::make_unique<Queue>();
    for (int r = 0; r < n; ++r) ends_.push_back(std::make_unique<End>(this, r));
  }
  MessageChannel* end(int rank) { return ends_[static_cast<std::size_t>(rank)].get(); }

 private:
  struct Queue {
    std::mutex m;
    std::condition_variable cv;
    std::deque<std::string> q;
  };
  Queue& queue(int from, int to) { return *queues_[static_cast<std::size_t>(from * n_ + to)]; }
  class End final : public MessageChannel {
   public:
    End(Loopback* l, int rank) : l_(l), rank_(rank) {}
    int rank() const override { return rank_; }
    int processes() const override { return l_->n_; }
    void send(int dest, const std::string& bytes) override {
      Queue& q = l_->queue(rank_, dest);
      {
        std::lock_guard lk(q.m);
        q.q.push_back(bytes);
      }
      q.cv.notify_all();
    }
    std::string receive(int source) override {
      Queue& q = l_->queue(source, rank_);
      std::unique_lock lk(q.m);
      q.cv.wait(lk, [&] { return !q.q.empty(); });
      std::string b = std::move(q.q.front());
      q.q.pop_front();
      return b;
    }

   private:
    Loopback* l_;
    int rank_;
  };
  int n_;
  std::vector<std::unique_ptr<Queue>> queues_;
  std::vector<std::unique_ptr<End>> ends_;
};

// Runs `opt` shared over n processes (threads here); returns process 0's trainer and result.
// `prepare` sets up process 0's trainer (checkpoint, resume) before the run.
std::pair<std::unique_ptr<Trainer>, TrainingResult> run_shared(const TrainerOptions& opt, int n, int unit_threads,
                                                                const std::function<void(Trainer&)>& prepare = {},
                                                                const std::function<void(const LogRow&)>& on_row = {}) {
  anchors();  // built once, before the threads
  Loopback net(n);
  std::vector<std::thread> others;
  std::vector<std::string> errors(static_cast<std::size_t>(n));
  for (int r = 1; r < n; ++r)
    others.emplace_back([&, r] {
      try {
        Trainer t(opt, env_factory());
        t.set_channel(net.end(r), unit_threads);
        EXPECT_EQ(t.replay().capacity(), 1u);  // a rank that only walks holds no replay
        const TrainingResult none = t.run(score_by_outputs());
        EXPECT_TRUE(none.log.empty());  // the log is process 0's
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(r)] = e.what();
      }
    });
  auto lead = std::make_unique<Trainer>(opt, env_factory());
  lead->set_channel(net.end(0), unit_threads);
  if (prepare) prepare(*lead);
  TrainingResult res = lead->run(score_by_outputs(), on_row);
  for (auto& t : others) t.join();
  for (const auto& e : errors) EXPECT_EQ(e, "");
  return {std::move(lead), std::move(res)};
}

TEST(TrainerShared, EqualsTheLockstepRunOnAnyProcessCount) {
  const TrainerOptions opt = apex_options(200);
  Trainer plain(opt, env_factory());
  const TrainingResult rp = plain.run(score_by_outputs());
  for (const int n : {2, 3, 5, 6}) {  // 6: one process without a unit
    for (const int threads : {1, 2}) {
      SCOPED_TRACE("processes " + std::to_string(n) + ", unit threads " + std::to_string(threads));
      auto [t, r] = run_shared(opt, n, threads);
      expect_same_state(*t, plain);
      expect_same_log(r.log, rp.log);
      EXPECT_TRUE(same_bits(r.best_actor.parameters(), rp.best_actor.parameters()));
      EXPECT_EQ(r.stop_reason, rp.stop_reason);
    }
  }
  EXPECT_EQ(Trainer::unit_owner(0, 1), 0);
  EXPECT_EQ(Trainer::unit_owner(3, 3), 2);
  EXPECT_EQ(Trainer::unit_owner(4, 3), 1);
}

TEST(TrainerShared, ItsCheckpointsResumeInOneProcessAndOnAnotherCount) {
  // A periodic checkpoint of a run on 3 processes holds the units' state fetched from the others:
  // resumed in one process, or on 2, it ends as the uninterrupted run.
  TrainerOptions opt = apex_options(200);
  opt.checkpoint_every = 50;
  const std::string identity = "trainer-test shared";
  TempFile ckpt("shared.ckpt"), kept("shared_at_100.ckpt");
  auto [a, ra] = run_shared(
      opt, 3, 1,
      [&](Trainer& t) {
        t.set_identity(identity);
        t.set_checkpoint(ckpt.path);
      },
      [&](const LogRow& row) {
        if (row.updates == 150) fs::copy_file(ckpt.path, kept.path);
      });
  ASSERT_TRUE(fs::exists(kept.path));
  TrainerOptions plain_opt = opt;
  plain_opt.checkpoint_every = 0;
  Trainer plain(plain_opt, env_factory());
  const TrainingResult rp = plain.run(score_by_outputs());
  expect_same_state(*a, plain);
  expect_same_log(ra.log, rp.log);

  Trainer one(opt, env_factory());
  one.set_identity(identity);
  one.resume(kept.path);
  EXPECT_EQ(one.learner().updates(), 100);
  const TrainingResult r1 = one.run(score_by_outputs());
  expect_same_state(one, plain);
  expect_same_log(r1.log, rp.log);

  auto [two, r2] = run_shared(opt, 2, 2, [&](Trainer& t) {
    t.set_identity(identity);
    t.resume(kept.path);
  });
  expect_same_state(*two, plain);
  expect_same_log(r2.log, rp.log);
}

TEST(TrainerShared, AStopFlagEndsEveryProcess) {
  TrainerOptions opt = apex_options(100000);
  std::atomic<bool> stop{false};
  anchors();
  Loopback net(3);
  std::vector<std::thread> others;
  for (int r = 1; r < 3; ++r)
    others.emplace_back([&, r] {
      Trainer t(opt, env_factory());
      t.set_channel(net.end(r), 1);
      t.run(score_by_outputs());
    });
  Trainer lead(opt, env_factory());
  lead.set_channel(net.end(0), 1);
  const learn::Evaluator base = score_by_outputs();
  const TrainingResult r = lead.run([&](const Mlp& a) {
    if (lead.learner().updates() >= 100) stop = true;
    return base(a);
  }, {}, &stop);
  for (auto& t : others) t.join();  // they end with process 0's run
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(lead.learner().updates(), 101);  // the update after that evaluation, as in one process
}

// Resuming a run whose update budget is already spent (e.g. `saunter train --resume` with the same
// --budget after the run finished) must not train further.
// (This once made one more update: the budget was tested only after an update.)
TEST(TrainerResume, ABudgetAlreadySpentIsNotExceeded) {
  const TrainerOptions opt = ddpg_options(100);
  TempFile ckpt("spent.ckpt");
  {
    Trainer t(opt, env_factory());
    t.set_checkpoint(ckpt.path);
    t.run(score_by_outputs());
    ASSERT_EQ(t.learner().updates(), 100);
  }
  Trainer t(opt, env_factory());
  t.resume(ckpt.path);
  const TrainingResult r = t.run(score_by_outputs());
  EXPECT_EQ(t.learner().updates(), 100);
  EXPECT_EQ(r.log.size(), 2u);
  EXPECT_EQ(r.log.back().updates, 100);
  EXPECT_EQ(r.stop_reason, "update budget spent");
}

TEST(TrainerResume, RefusesAnotherIdentityAndATruncatedFile) {
  const TrainerOptions opt = ddpg_options(100);
  TempFile ckpt("refuse.ckpt");
  {
    Trainer t(opt, env_factory());
    t.set_identity("run one");
    t.set_checkpoint(ckpt.path);
    t.run(score_by_outputs());
  }
  ASSERT_TRUE(fs::exists(ckpt.path));
  {
    Trainer t(opt, env_factory());
    t.set_identity("run two");
    try {
      t.resume(ckpt.path);
      ADD_FAILURE() << "resumed a checkpoint of another identity";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(ckpt.path.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("other options"), std::string::npos) << e.what();
    }
  }
  {
    // The same identity resumes.
    Trainer t(opt, env_factory());
    t.set_identity("run one");
    EXPECT_NO_THROW(t.resume(ckpt.path));
    EXPECT_EQ(t.learner().updates(), 100);
  }
  const auto size = fs::file_size(ckpt.path);
  for (const double frac : {0.0, 0.01, 0.5, 0.99}) {
    TempFile cut("truncated.ckpt");
    fs::copy_file(ckpt.path, cut.path);
    fs::resize_file(cut.path, static_cast<std::uintmax_t>(frac * static_cast<double>(size)));
    Trainer t(opt, env_factory());
    t.set_identity("run one");
    try {
      t.resume(cut.path);
      ADD_FAILURE() << "resumed a checkpoint cut at " << frac;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(cut.path.string()), std::string::npos) << frac << ": " << e.what();
    }
  }
  {
    TempFile missing("missing.ckpt");
    Trainer t(opt, env_factory());
    t.set_identity("run one");
    EXPECT_THROW(t.resume(missing.path), std::invalid_argument);
  }
}

// A small Ape-X run: tiny networks and replay, one unit with parameter noise and priorities (so
// every kind of section is in its checkpoint: the unit's four networks and its perturbed actor), a
// few updates.
TrainerOptions tiny_options() {
  TrainerOptions o = apex_options(4);
  o.units = learn::unit_allocation("parameter:1");
  o.ddpg.actor_hidden = {4};
  o.ddpg.critic_hidden = {4};
  o.replay.capacity = 24;
  o.batch_size = 4;
  o.warmup = 8;
  o.eval_every = 2;
  o.unit_batch = 4;
  o.sync_every = 4;
  o.updates_per_insert = 1.0;
  return o;
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Every truncation and every single-bit flip of a checkpoint is refused with a one-line message
// naming the file; nothing is resumed silently into a wrong state.
TEST(TrainerResume, RefusesEveryTruncationAndEveryBitFlipOfASmallCheckpoint) {
  const TrainerOptions opt = tiny_options();
  TempFile ckpt("small.ckpt");
  {
    Trainer t(opt, env_factory());
    t.set_identity("small");
    t.set_checkpoint(ckpt.path);
    t.run(score_by_outputs());
    ASSERT_EQ(t.learner().updates(), 4);
  }
  const std::string bytes = file_bytes(ckpt.path);
  ASSERT_GT(bytes.size(), 1000u);
  RecordProperty("checkpoint_bytes", static_cast<int>(bytes.size()));
  // One trainer for every attempt: a refused resume leaves it unusable, but that does not matter
  // here, and every attempt must throw whatever state it starts from. From memory, as files would
  // make this I/O-bound.
  Trainer t(opt, env_factory());
  t.set_identity("small");
  auto error_of = [&](const std::string& content) -> std::string {
    std::istringstream is(content);
    try {
      t.resume(is, "small.ckpt");
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string prefix = "checkpoint small.ckpt: ";
  auto expect_refused = [&](const std::string& e, const std::string& what) {
    ASSERT_EQ(e.rfind(prefix, 0), 0u) << what << ": " << e;
    ASSERT_EQ(e.find('\n'), std::string::npos) << what << ": " << e;
  };
  for (std::size_t len = 0; len < bytes.size(); ++len) expect_refused(error_of(bytes.substr(0, len)), "cut at " + std::to_string(len));
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ (1 << (at % 8)));
    expect_refused(error_of(flipped), "bit flip at byte " + std::to_string(at));
  }
  // The message names the section: the learner's actor, then a unit's.
  const std::size_t actor = bytes.find("ACTR");
  ASSERT_NE(actor, std::string::npos);
  std::string flipped = bytes;
  flipped[actor + 40] ^= 0x04;
  EXPECT_EQ(error_of(flipped), prefix + "section 'ACTR' is corrupt (checksum mismatch)");
  const std::size_t unit_actor = bytes.find("ACTR", bytes.find("UNIT"));
  ASSERT_NE(unit_actor, std::string::npos);
  flipped = bytes;
  flipped[unit_actor + 40] ^= 0x04;
  EXPECT_EQ(error_of(flipped), prefix + "interaction unit 0: section 'ACTR' is corrupt (checksum mismatch)");
  EXPECT_EQ(error_of(bytes + "x"), prefix + "bytes after its end section");
  // The intact file still resumes, into the state it was written in.
  Trainer u(opt, env_factory());
  u.set_identity("small");
  u.resume(ckpt.path);
  EXPECT_EQ(u.learner().updates(), 4);
  EXPECT_EQ(u.result().log.size(), 2u);
  EXPECT_EQ(u.replay().check_invariants(), "");
}

TEST(TrainerResume, RefusesAnOldFormatAndAForeignFile) {
  const TrainerOptions opt = tiny_options();
  TempFile f("old.ckpt");
  Trainer t(opt, env_factory());
  auto error_of = [&](const std::string& content) -> std::string {
    write_bytes(f.path, content);
    try {
      t.resume(f.path);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  // Format 1 began with the tags "SNTR" "trn1" and the identity.
  const std::string old = error_of(std::string("SNTRtrn1") + std::string(8, '\0') + "whatever follows");
  EXPECT_NE(old.find("checkpoint " + f.path.string() + ": written by an earlier saunter (checkpoint format 1)"),
            std::string::npos)
      << old;
  EXPECT_EQ(error_of("a text file, not a checkpoint at all\n"),
            "checkpoint " + f.path.string() + ": not a saunter training checkpoint (bad magic number)");
  EXPECT_EQ(error_of(""), "checkpoint " + f.path.string() + ": truncated (no complete file header: 0 of 24 bytes)");
}

// ---- stop flag -----------------------------------------------------------------------------------

TEST(TrainerStop, AFlagSetByTheEvaluatorInterruptsTheRun) {
  TrainerOptions opt = ddpg_options(100000);
  opt.eval_every = 40;
  std::atomic<bool> stop{false};
  std::vector<learn::Vector> evaluated;
  const learn::Evaluator base = score_by_outputs();
  int calls = 0;
  auto evaluate = [&](const Mlp& actor) {
    evaluated.push_back(actor.parameters());
    if (++calls == 2) stop.store(true);
    return base(actor);
  };
  TempFile ckpt("stop.ckpt");
  Trainer t(opt, env_factory());
  t.set_checkpoint(ckpt.path);
  const TrainingResult r = t.run(evaluate, {}, &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.stop_reason, "interrupted");
  EXPECT_FALSE(r.reached_target);
  // Stopped at the update after the second evaluation, which adds no evaluation of its own (the
  // uninterrupted run has none there: a resumed run must end with the same curve).
  EXPECT_EQ(t.learner().updates(), 2 * opt.eval_every + 1);
  ASSERT_EQ(r.log.size(), 2u);
  EXPECT_EQ(r.log.back().updates, 2 * opt.eval_every);
  EXPECT_EQ(evaluated.size(), 2u);
  EXPECT_TRUE(fs::exists(ckpt.path));
  // best_actor is an evaluated actor, the first with the highest success, evaluated at best_updates.
  std::size_t best = 0;
  for (std::size_t i = 1; i < r.log.size(); ++i)
    if (r.log[i].score.success > r.log[best].score.success) best = i;
  EXPECT_EQ(r.best_updates, r.log[best].updates);
  EXPECT_EQ(r.best.success, r.log[best].score.success);
  ASSERT_EQ(evaluated.size(), r.log.size());
  EXPECT_TRUE(same_bits(r.best_actor.parameters(), evaluated[best]));
}

TEST(TrainerStop, AFlagSetBeforeTheWarmupEndsStopsAtOnce) {
  TrainerOptions opt = ddpg_options(100000);
  std::atomic<bool> stop{true};
  Trainer t(opt, env_factory());
  const TrainingResult r = t.run(score_by_outputs(), {}, &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.stop_reason, "interrupted");
  EXPECT_EQ(t.learner().updates(), 0);
  EXPECT_EQ(r.log.size(), 0u);  // nothing evaluated: the interruption adds no row
  EXPECT_EQ(r.best_updates, -1);
}

// ---- threaded Ape-X ------------------------------------------------------------------------------

TEST(TrainerThreaded, ApexFinishesWithinTheSampleToInsertLimit) {
  TrainerOptions opt = apex_options(400);
  opt.threaded = true;
  opt.eval_every = 100;
  opt.n_step = 1;  // one transition per step
  std::vector<LogRow> rows;
  Trainer t(opt, env_factory(20));
  const TrainingResult r = t.run(score_by_outputs(), [&](const LogRow& row) { rows.push_back(row); });
  EXPECT_EQ(t.learner().updates(), opt.max_updates);
  EXPECT_EQ(r.stop_reason, "update budget spent");
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(t.replay().check_invariants(), "");
  ASSERT_EQ(r.log.size(), 4u);
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].updates, static_cast<long>(100 * (i + 1)));
    EXPECT_EQ(r.log[i].updates, rows[i].updates);
  }
  // At n = 1 every step inserts one transition. The learner can only have made its last update if
  // enough had come in; units start a batch only while within `slack` of the limit, and every unit
  // may be in the middle of one batch.
  const double slack = static_cast<double>(opt.unit_batch) * static_cast<double>(opt.units.size());
  const double steps = static_cast<double>(t.env_steps());
  EXPECT_EQ(t.replay().inserted(), static_cast<std::uint64_t>(t.env_steps()));
  EXPECT_GE(steps, static_cast<double>(opt.warmup) + static_cast<double>(opt.max_updates - 1) / opt.updates_per_insert - 1.0);
  EXPECT_LE(steps, static_cast<double>(opt.warmup) + static_cast<double>(opt.max_updates) / opt.updates_per_insert + 2.0 * slack);
  // Which unit ran how many steps depends on the scheduler, so whether the parameter-noise unit has
  // finished an episode (and adapted) is not fixed here; the lock-step test checks the adaptation.
  EXPECT_GT(r.log.back().episodes, 4);
  EXPECT_GT(r.log.back().param_sigma, 0.0);
  EXPECT_EQ(opt.units[3].kind, NoiseKind::parameter);
}

TEST(TrainerThreaded, StopFlagInterruptsAThreadedRun) {
  TrainerOptions opt = apex_options(1000000);
  opt.threaded = true;
  opt.eval_every = 50;
  std::atomic<bool> stop{false};
  const learn::Evaluator base = score_by_outputs();
  int calls = 0;
  auto evaluate = [&](const Mlp& actor) {
    if (++calls == 2) stop.store(true);
    return base(actor);
  };
  Trainer t(opt, env_factory(20));
  const TrainingResult r = t.run(evaluate, {}, &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.stop_reason, "interrupted");
  // Stopped at the next update, or, if the learner had to wait for the units, at the second
  // evaluation itself; the interruption adds no row.
  const long u = t.learner().updates();
  EXPECT_TRUE(u == 100 || u == 101) << u;
  EXPECT_EQ(r.log.size(), 2u);
  EXPECT_EQ(r.log.back().updates, 100);
  EXPECT_EQ(t.replay().check_invariants(), "");
}

// An exception from the evaluator (or from the learner's update, e.g. update_priorities() on the
// non-finite TD errors of a diverged critic) ends run() with that exception.
TEST(TrainerLockstep, AnEvaluatorExceptionPropagates) {
  Trainer t(ddpg_options(1000), env_factory());
  EXPECT_THROW(t.run([](const Mlp&) -> EvaluationScore { throw std::runtime_error("evaluation failed"); }),
               std::runtime_error);
}

// The same in a threaded run. The check runs in a child process, because the failure it guards
// against takes the whole process down.
// (Unit threads still joinable while the exception unwound once called std::terminate; the
// threaded loop now stops and joins them, then rethrows. Exceptions in a unit thread, e.g. a
// diverged actor's NaN action, end the run the same way.)
TEST(TrainerThreaded, AnEvaluatorExceptionPropagates) {
  EXPECT_EXIT(
      {
        TrainerOptions opt = apex_options(1000);
        opt.threaded = true;
        Trainer t(opt, env_factory(20));
        try {
          t.run([](const Mlp&) -> EvaluationScore { throw std::runtime_error("evaluation failed"); });
        } catch (const std::runtime_error&) {
          std::exit(0);
        }
        std::exit(1);
      },
      ::testing::ExitedWithCode(0), "");
}

// ---- noise allocations and options ---------------------------------------------------------------

std::vector<NoiseKind> kinds(const std::vector<NoiseOptions>& units) {
  std::vector<NoiseKind> k;
  for (const auto& u : units) k.push_back(u.kind);
  return k;
}

TEST(TrainerAllocation, PresetsAndCustomLists) {
  using K = NoiseKind;
  EXPECT_EQ(kinds(learn::unit_allocation("ddpg")), (std::vector<K>{K::ou}));
  EXPECT_EQ(kinds(learn::unit_allocation("apex-2")), (std::vector<K>{K::gaussian, K::ou}));
  EXPECT_EQ(kinds(learn::unit_allocation("apex-4")), (std::vector<K>{K::gaussian, K::gaussian, K::ou, K::parameter}));
  EXPECT_EQ(kinds(learn::unit_allocation("apex-6")),
            (std::vector<K>{K::gaussian, K::gaussian, K::ou, K::ou, K::parameter, K::parameter}));
  EXPECT_EQ(kinds(learn::unit_allocation("gaussian:3,parameter:1")),
            (std::vector<K>{K::gaussian, K::gaussian, K::gaussian, K::parameter}));
  EXPECT_EQ(kinds(learn::unit_allocation("ou")), (std::vector<K>{K::ou}));
  EXPECT_EQ(kinds(learn::unit_allocation("parameter:2,ou:1")), (std::vector<K>{K::parameter, K::parameter, K::ou}));
  EXPECT_EQ(learn::unit_allocation("gaussian:64").size(), 64u);

  // The base supplies the scales of every unit.
  NoiseOptions base;
  base.sigma = 0.2;
  base.param_target = 0.07;
  for (const auto& u : learn::unit_allocation("apex-6", base)) {
    EXPECT_EQ(u.sigma, 0.2);
    EXPECT_EQ(u.param_target, 0.07);
  }
}

TEST(TrainerAllocation, BadSpecsThrowNamingTheField) {
  for (const std::string bad : {"", "apex-3", "gauss:2", "gaussian:0", "gaussian:-1", "gaussian:x", "gaussian:2x",
                                "gaussian:65", "gaussian:40,ou:40", "gaussian:2,,ou:1", "gaussian:", ",", "DDPG"}) {
    try {
      learn::unit_allocation(bad);
      ADD_FAILURE() << "'" << bad << "' accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(e.field(), "actors") << bad << ": " << e.what();
    }
  }
}

TEST(TrainerOptionsValidate, RejectsBadOptions) {
  const TrainerOptions good = ddpg_options(100);
  EXPECT_NO_THROW(good.validate());
  EXPECT_NO_THROW(apex_options(100).validate());
  auto rejects = [&](const std::function<void(TrainerOptions&)>& change, const std::string& needle) {
    TrainerOptions o = good;
    change(o);
    try {
      o.validate();
      ADD_FAILURE() << "accepted; expected an error naming '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    // The constructor validates too.
    EXPECT_THROW((Trainer{o, env_factory()}), std::invalid_argument) << needle;
  };
  rejects([](TrainerOptions& o) { o.units = learn::unit_allocation("apex-4"); }, "layer normalisation");
  rejects([](TrainerOptions& o) { o.units = learn::unit_allocation("parameter:1"); }, "parameter");
  rejects([](TrainerOptions& o) { o.max_updates = 0; o.max_seconds = 0.0; }, "budget");
  rejects([](TrainerOptions& o) { o.max_updates = -1; }, "update budget");
  rejects([](TrainerOptions& o) { o.max_seconds = -1.0; }, "time budget");
  rejects([](TrainerOptions& o) { o.max_seconds = std::nan(""); }, "time budget");
  rejects([](TrainerOptions& o) { o.units.clear(); }, "interaction unit");
  rejects([](TrainerOptions& o) { o.units.assign(65, NoiseOptions{}); }, "64");
  rejects([](TrainerOptions& o) { o.batch_size = 0; }, "batch size");
  rejects([](TrainerOptions& o) { o.unit_lanes = 3; }, "unit_lanes");
  rejects([](TrainerOptions& o) { o.gamma = 1.0; }, "gamma");
  rejects([](TrainerOptions& o) { o.gamma = 0.0; }, "gamma");
  rejects([](TrainerOptions& o) { o.n_step = 0; }, "n-step");
  rejects([](TrainerOptions& o) { o.n_step = 101; }, "n-step");
  rejects([](TrainerOptions& o) { o.warmup = 0; }, "warmup");
  rejects([](TrainerOptions& o) { o.warmup = 5001; }, "warmup");
  rejects([](TrainerOptions& o) { o.beta0 = 1.5; }, "beta0");
  rejects([](TrainerOptions& o) { o.beta_anneal_updates = 0; }, "beta");
  rejects([](TrainerOptions& o) { o.updates_per_insert = 0.0; }, "updates per insert");
  rejects([](TrainerOptions& o) { o.updates_per_insert = 65.0; }, "updates per insert");
  rejects([](TrainerOptions& o) { o.unit_batch = 0; }, "unit batch");
  rejects([](TrainerOptions& o) { o.sync_every = 0; }, "sync-every");
  rejects([](TrainerOptions& o) { o.eval_every = 0; }, "eval-every");
  rejects([](TrainerOptions& o) { o.stop_at_success = 1.5; }, "stop-at");
  rejects([](TrainerOptions& o) { o.checkpoint_every = -1; }, "checkpoint-every");
  rejects([](TrainerOptions& o) { o.ddpg.tau = 0.0; }, "tau");
  rejects([](TrainerOptions& o) { o.replay.capacity = 0; }, "capacity");
  rejects([](TrainerOptions& o) { o.units.front().sigma = -0.1; }, "sigma");

  // A time budget alone is a budget.
  TrainerOptions t = good;
  t.max_updates = 0;
  t.max_seconds = 1.0;
  EXPECT_NO_THROW(t.validate());
}

TEST(TrainerStopAtSuccess, StopsOnceAnEvaluationReachesTheTarget) {
  TrainerOptions opt = ddpg_options(100000);
  opt.stop_at_success = 0.5;
  int calls = 0;
  auto evaluate = [&](const Mlp&) {
    EvaluationScore s;
    s.success = ++calls == 3 ? 0.75 : 0.25;
    return s;
  };
  Trainer t(opt, env_factory());
  const TrainingResult r = t.run(evaluate);
  EXPECT_TRUE(r.reached_target);
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(r.stop_reason, "reached the target success rate");
  EXPECT_EQ(t.learner().updates(), 3 * opt.eval_every);
  EXPECT_EQ(r.best_updates, 3 * opt.eval_every);
  EXPECT_EQ(r.best.success, 0.75);
  EXPECT_TRUE(same_bits(r.best_actor.parameters(), t.learner().actor().parameters()));
}

// ---- n-step transitions of an interaction unit ---------------------------------------------------

// The learner's initial networks with the actor's output bias set so that it asks for
// tanh(bias) * u_max whatever it sees (the last parameter is the output bias).
learn::NetworkSnapshot constant_policy(double bias) {
  learn::DdpgOptions d;
  d.actor_hidden = {16, 16};
  d.critic_hidden = {16, 16};
  learn::Rng rng(5);
  const learn::DdpgLearner l(4, 1, d, rng);
  learn::NetworkSnapshot nets = l.networks();
  auto& p = nets.actor.parameters();
  p[p.size() - 1] = static_cast<float>(bias);
  return nets;
}

struct Played {
  learn::TransitionBatch tb;
  std::vector<learn::EpisodeRecord> episodes;
};

Played play(int n_step, double gamma, const learn::NetworkSnapshot& nets, const learn::WalkingEnvOptions& eo,
            double sigma, int steps) {
  NoiseOptions noise;
  noise.kind = NoiseKind::gaussian;
  noise.sigma = sigma;
  learn::InteractionUnit unit(learn::WalkingEnv(model(), anchors(), {}, eo), noise, gamma, n_step, 99);
  unit.refresh(nets);
  Played p;
  p.tb.clear(4, 1);
  // In pieces, so the pending window is carried across collect() calls.
  for (int done = 0; done < steps; done += 7) unit.collect(std::min(7, steps - done), p.tb, p.episodes);
  EXPECT_EQ(unit.steps_taken(), steps);
  return p;
}

// Same seed, same networks, same noise: a unit with n = 1 plays the same episodes and its
// transitions give the per-step rewards r_k and the falls; the n-step unit must fold them.
struct NStepCounts {
  int falls = 0, truncations = 0;  ///< finished episodes by how they ended
  int cut_short = 0;               ///< transitions of fewer than n steps that end at a truncation
  int full_before_fall = 0;        ///< n-step transitions in an episode that falls, bootstrapped
  int full_to_fall = 0;            ///< n-step transitions whose last step fell (discount 0)
};

NStepCounts expect_n_step_transitions(const learn::NetworkSnapshot& nets, const learn::WalkingEnvOptions& eo,
                                      double sigma, int n, double gamma, int steps) {
  NStepCounts counts;
  const Played one = play(1, gamma, nets, eo, sigma, steps);
  const Played many = play(n, gamma, nets, eo, sigma, steps);
  EXPECT_EQ(one.episodes.size(), many.episodes.size());
  EXPECT_EQ(one.tb.size(), steps);  // n = 1: one transition per step
  if (one.episodes.size() != many.episodes.size() || one.tb.size() != steps) return counts;

  // Split the one-step transitions into the finished episodes (the rest is pending in `many`).
  std::size_t k = 0;
  for (std::size_t e = 0; e < one.episodes.size(); ++e) {
    const auto& ep = one.episodes[e];
    EXPECT_EQ(ep.steps, many.episodes[e].steps);
    EXPECT_EQ(ep.fell, many.episodes[e].fell);
    const auto len = static_cast<std::size_t>(ep.steps);
    double ret = 0.0;
    for (std::size_t t = 0; t < len; ++t) {
      EXPECT_FLOAT_EQ(one.tb.discount[static_cast<Eigen::Index>(k + t)],
                      ep.fell && t + 1 == len ? 0.0f : static_cast<float>(gamma));
      ret += static_cast<double>(one.tb.reward[static_cast<Eigen::Index>(k + t)]);
    }
    EXPECT_NEAR(ret, ep.episode_return, 1e-4 * static_cast<double>(len)) << "episode " << e;
    (ep.fell ? counts.falls : counts.truncations) += 1;
    if (!ep.fell) {
      EXPECT_EQ(ep.steps, eo.max_steps);
    }
    k += len;
  }
  // Transitions of the n-step unit: those of the finished episodes, then one for every step of the
  // unfinished one that already has n steps after it.
  const std::size_t unfinished = static_cast<std::size_t>(steps) - k;
  const std::size_t expected = k + (unfinished >= static_cast<std::size_t>(n) ? unfinished - static_cast<std::size_t>(n) + 1 : 0);
  EXPECT_EQ(static_cast<std::size_t>(many.tb.size()), expected);
  if (static_cast<std::size_t>(many.tb.size()) != expected) return counts;

  std::size_t episode_start = 0, e = 0;
  for (std::size_t t = 0; t < expected; ++t) {
    while (e < one.episodes.size() && t >= episode_start + static_cast<std::size_t>(one.episodes[e].steps)) {
      episode_start += static_cast<std::size_t>(one.episodes[e].steps);
      ++e;
    }
    const bool finished = e < one.episodes.size();
    const std::size_t end = finished ? episode_start + static_cast<std::size_t>(one.episodes[e].steps) : static_cast<std::size_t>(steps);
    const std::size_t m = std::min<std::size_t>(static_cast<std::size_t>(n), end - t);  // steps folded in
    const bool to_fall = finished && one.episodes[e].fell && t + m == end;
    double ret = 0.0, g = 1.0;
    for (std::size_t j = 0; j < m; ++j) {
      ret += g * static_cast<double>(one.tb.reward[static_cast<Eigen::Index>(t + j)]);
      g *= gamma;
    }
    const auto ti = static_cast<Eigen::Index>(t);
    EXPECT_NEAR(many.tb.reward[ti], ret, 1e-5) << "transition " << t;
    EXPECT_FLOAT_EQ(many.tb.discount[ti], to_fall ? 0.0f : static_cast<float>(std::pow(gamma, static_cast<double>(m))))
        << "transition " << t << " (" << m << " steps, fall " << to_fall << ")";
    if (!to_fall && m < static_cast<std::size_t>(n)) ++counts.cut_short;
    if (finished && one.episodes[e].fell && m == static_cast<std::size_t>(n)) ++(to_fall ? counts.full_to_fall : counts.full_before_fall);
    EXPECT_TRUE(many.tb.obs.col(ti) == one.tb.obs.col(ti)) << "transition " << t;
    EXPECT_EQ(many.tb.action(0, ti), one.tb.action(0, ti)) << "transition " << t;
    // The bootstrap state is the observation m steps later: that of the last one-step transition.
    EXPECT_TRUE(many.tb.next_obs.col(ti) == one.tb.next_obs.col(static_cast<Eigen::Index>(t + m - 1)))
        << "transition " << t;
  }
  return counts;
}

TEST(InteractionUnit, NStepTransitionsFoldRewardsAndStopAtTruncation) {
  // Noise on a zero policy at the passive gaits: short episodes that end by truncation.
  const learn::NetworkSnapshot nets = constant_policy(0.0);
  learn::WalkingEnvOptions eo = env_options(6);
  const NStepCounts c = expect_n_step_transitions(nets, eo, 0.05, 3, 0.9, 100);
  EXPECT_GE(c.truncations, 8) << c.falls << " falls";
  EXPECT_EQ(c.cut_short, 2 * c.truncations);  // the last two of each truncated episode: gamma^2, gamma
  // n longer than the episode: every transition is cut short.
  const NStepCounts d = expect_n_step_transitions(nets, eo, 0.05, 10, 0.8, 40);
  EXPECT_GE(d.truncations, 3) << d.falls << " falls";
  EXPECT_EQ(d.cut_short, 6 * d.truncations);
}

TEST(InteractionUnit, NStepTransitionsEndWithDiscountZeroAtAFall) {
  // A constant 0.2 N m (tanh(0.2) u_max) with noise: most episodes fall after a few steps.
  learn::WalkingEnvOptions eo = env_options(12);
  eo.u_max = 1.0;
  const learn::NetworkSnapshot nets = constant_policy(0.2);
  const NStepCounts c = expect_n_step_transitions(nets, eo, 0.1, 3, 0.9, 150);
  EXPECT_GE(c.falls, 10) << "too few falls to test; truncations " << c.truncations;
  EXPECT_GE(c.full_before_fall, 5);  // gamma^3, in an episode that later falls
  EXPECT_GE(c.full_to_fall, 3);      // three rewards, the last the fall penalty, discount 0
}

}  // namespace
}  // namespace saunter
