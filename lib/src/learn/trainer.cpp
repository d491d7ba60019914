#include "saunter/learn/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
#include <span>
#include <sstream>
#include <stdexcept>
#include <iterator>
#include <string_view>
#include <thread>

#include "saunter/util/atomic_file.hpp"
#include "saunter/util/binary_codec.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/util/parallel.hpp"

namespace saunter::learn {

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Stream ids for derive_seed: one per unit (0, 1, ...), and these for the learner's own streams.
constexpr std::uint64_t kLearnerInitStream = 1u << 20;
constexpr std::uint64_t kLearnerSampleStream = (1u << 20) + 1;

// Across processes: process 0's commands (the first byte of a message) and the others' replies.
enum Command : char { kStart = 'S', kRound = 'R', kFetch = 'F', kEnd = 'E' };
enum Reply : char { kBatches = 'B', kStates = 'U', kFailed = 'X' };

std::vector<std::size_t> units_of(int process, int processes, std::size_t units) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < units; ++i)
    if (Trainer::unit_owner(i, processes) == process) v.push_back(i);
  return v;
}

// A unit's round on its way to process 0: its transitions, finished episodes, and noise sigma.
void write_round(std::ostream& os, const TransitionBatch& tb, const std::vector<EpisodeRecord>& eps, double sigma) {
  SectionWriter w("BTCH");
  w.array(tb.obs);
  w.array(tb.action);
  w.array(tb.next_obs);
  w.array(tb.reward);
  w.array(tb.discount);
  w.array(tb.td_errors);
  w.pod(static_cast<std::uint64_t>(eps.size()));
  for (const auto& e : eps) {
    w.pod(e.episode_return);
    w.pod(static_cast<std::int32_t>(e.steps));
    w.flag(e.fell);
  }
  w.pod(sigma);
  w.write_to(os);
}

double read_round(std::istream& is, TransitionBatch& tb, std::vector<EpisodeRecord>& eps) {
  SectionReader r(is, "BTCH");
  tb.obs = r.array<Matrix>();
  tb.action = r.array<Matrix>();
  tb.next_obs = r.array<Matrix>();
  tb.reward = r.array<Eigen::RowVectorXf>();
  tb.discount = r.array<Eigen::RowVectorXf>();
  tb.td_errors = r.array<Eigen::RowVectorXd>();
  const auto n = r.count(sizeof(double) + sizeof(std::int32_t) + 1);
  eps.resize(n);
  for (auto& e : eps) {
    e.episode_return = r.pod<double>();
    e.steps = r.pod<std::int32_t>();
    e.fell = r.flag();
  }
  const double sigma = r.pod<double>();
  r.finish();
  return sigma;
}

}  // namespace

void TrainerOptions::validate() const {
  ddpg.validate();
  replay.validate();
  if (units.empty()) throw std::invalid_argument("training needs at least one interaction unit");
  if (units.size() > 64) throw std::invalid_argument("at most 64 interaction units");
  for (const auto& u : units) u.validate();
  if (batch_size < 1 || batch_size > 65536) throw std::invalid_argument("batch size must be in [1, 65536]");
  if (!(gamma > 0.0 && gamma < 1.0)) throw std::invalid_argument("gamma must be in (0, 1)");
  if (n_step < 1 || n_step > 100) throw std::invalid_argument("n-step must be in [1, 100]");
  if (warmup < 1) throw std::invalid_argument("warmup must be >= 1 transition");
  if (static_cast<std::size_t>(warmup) > replay.capacity) throw std::invalid_argument("warmup must not exceed the replay capacity");
  if (!(beta0 >= 0.0 && beta0 <= 1.0)) throw std::invalid_argument("beta0 must be in [0, 1]");
  if (beta_anneal_updates < 1) throw std::invalid_argument("beta anneal updates must be >= 1");
  if (!(updates_per_insert > 0.0 && updates_per_insert <= 64.0))
    throw std::invalid_argument("updates per insert (sample-to-insert limit) must be in (0, 64]");
  if (unit_batch < 1 || unit_batch > 100000) throw std::invalid_argument("unit batch must be in [1, 100000] steps");
  if (sync_every < 1) throw std::invalid_argument("sync-every must be >= 1 step");
  if (!(max_seconds >= 0.0) || !std::isfinite(max_seconds)) throw std::invalid_argument("time budget must be >= 0 s");
  if (max_updates < 0) throw std::invalid_argument("update budget must be >= 0");
  if (max_seconds == 0.0 && max_updates == 0) throw std::invalid_argument("set a time or an update budget");
  if (eval_every < 1) throw std::invalid_argument("eval-every must be >= 1 update");
  if (!(stop_at_success >= 0.0 && stop_at_success <= 1.0)) throw std::invalid_argument("stop-at success must be in [0, 1]");
  if (checkpoint_every < 0) throw std::invalid_argument("checkpoint-every must be >= 0");
  try {
    validate_lanes(unit_lanes);
  } catch (const OptionError& e) {
    throw OptionError("unit_lanes", std::to_string(unit_lanes), e.reason());
  }
  bool param = false;
  for (const auto& u : units) param = param || u.kind == NoiseKind::parameter;
  if (param && !ddpg.actor_layer_norm)
    throw std::invalid_argument("parameter-space noise needs layer normalisation in the actor (Plappert et al.)");
}

Trainer::Trainer(TrainerOptions opt, const EnvFactory& make_env) : opt_(std::move(opt)) {
  opt_.validate();
  std::vector<WalkingEnv> envs;
  for (std::size_t i = 0; i < opt_.units.size(); ++i) envs.push_back(make_env(static_cast<int>(i)));
  const int obs_dim = envs.front().observation_dim();
  Rng init(derive_seed(opt_.seed, kLearnerInitStream));
  learner_ = DdpgLearner(obs_dim, 1, opt_.ddpg, init);
  replay_ = std::make_unique<ReplayBuffer>(obs_dim, 1, opt_.replay);
  learner_rng_.seed(derive_seed(opt_.seed, kLearnerSampleStream));
  for (std::size_t i = 0; i < envs.size(); ++i) {
    units_.emplace_back(std::move(envs[i]), opt_.units[i], opt_.gamma, opt_.n_step, derive_seed(opt_.seed, i),
                        opt_.unit_priorities);
    units_.back().refresh(learner_.networks());
  }
  since_sync_.assign(units_.size(), 0);
  result_.best_actor = learner_.actor();
}

Trainer::~Trainer() = default;

double Trainer::wall_time() const { return wall_offset_ + (now_seconds() - start_); }

bool Trainer::budget_spent(double now) const {
  return (opt_.max_updates > 0 && learner_.updates() >= opt_.max_updates) ||
         (opt_.max_seconds > 0.0 && now >= opt_.max_seconds);
}

bool Trainer::can_update() const {
  // A run resumed with its update budget already spent must not update again.
  if (opt_.max_updates > 0 && learner_.updates() >= opt_.max_updates) return false;
  const auto inserted = static_cast<double>(replay_->inserted());
  if (replay_->size() < static_cast<std::size_t>(opt_.warmup)) return false;
  return static_cast<double>(learner_.updates()) < opt_.updates_per_insert * (inserted - static_cast<double>(opt_.warmup) + 1.0);
}

void Trainer::learner_update() {
  const double frac = std::min(1.0, static_cast<double>(learner_.updates()) / static_cast<double>(opt_.beta_anneal_updates));
  const double beta = opt_.beta0 + (1.0 - opt_.beta0) * frac;
  replay_->sample(opt_.batch_size, beta, learner_rng_, batch_);
  last_stats_ = learner_.update(batch_, &td_);
  if (opt_.replay.prioritized) replay_->update_priorities(batch_.ids, td_);
}

void Trainer::collect_and_insert(std::size_t i, TransitionBatch& tb, std::vector<EpisodeRecord>& eps) {
  tb.clear(learner_.obs_dim(), 1);
  eps.clear();
  units_[i].collect(opt_.unit_batch, tb, eps);
  prioritise_and_insert(i, tb);
}

void Trainer::prioritise_and_insert(std::size_t i, TransitionBatch& tb) {
  if (opt_.unit_priorities) units_[i].compute_priorities(tb);
  insert(tb);
}

UnitLanes Trainer::make_unit_lanes(int group) const {
  const WalkingEnv& env = units_.front().env();
  return UnitLanes(env.model_ptr(), env.options().integrator, lockstep_unit_lanes(), group);
}

void Trainer::insert(const TransitionBatch& tb) {
  if (tb.size() > 0)
    replay_->insert(tb.obs, tb.action, tb.reward, tb.next_obs, tb.discount,
                    tb.td_errors.size() > 0 ? &tb.td_errors : nullptr);
  env_steps_ += opt_.unit_batch;
}

void Trainer::add_episodes(const std::vector<EpisodeRecord>& eps) {
  for (const auto& e : eps) {
    ++episodes_;
    ++returns_;
    return_sum_ += e.episode_return;
    falls_ += e.fell ? 1 : 0;
  }
}

bool Trainer::after_update(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                           double now, bool stop_requested) {
  const long u = learner_.updates();
  const bool interrupted = stop_requested;
  const bool out_of_updates = opt_.max_updates > 0 && u >= opt_.max_updates;
  const bool out_of_time = opt_.max_seconds > 0.0 && now >= opt_.max_seconds;
  const bool ending = interrupted || out_of_updates || out_of_time;
  const bool evaluated_now = !result_.log.empty() && result_.log.back().updates == u;
  // An interruption evaluates nothing: a row (or a new best) at the moment of a Ctrl-C would not be
  // in the uninterrupted run, and the resumed run must end with the same curve and policy.
  const bool due = (u > 0 && u % opt_.eval_every == 0) || out_of_updates || out_of_time;
  if (due && !evaluated_now) {
    LogRow row;
    row.score = evaluate(learner_.actor());
    row.wall_time = wall_time();
    row.env_steps = env_steps_.load();
    row.updates = u;
    row.episodes = episodes_;
    row.mean_return = returns_ > 0 ? return_sum_ / static_cast<double>(returns_) : std::numeric_limits<double>::quiet_NaN();
    row.fall_rate = returns_ > 0 ? static_cast<double>(falls_) / static_cast<double>(returns_) : 0.0;
    row.critic_loss = last_stats_.critic_loss;
    row.mean_q = last_stats_.mean_q;
    row.actor_grad_norm = last_stats_.actor_grad_norm;
    row.critic_grad_norm = last_stats_.critic_grad_norm;
    row.mean_abs_td = last_stats_.mean_abs_td;
    double sig = 0.0;
    int np = 0;
    for (std::size_t i = 0; i < units_.size(); ++i)
      if (units_[i].noise().kind == NoiseKind::parameter) {
        sig += unit_sigma(i);
        ++np;
      }
    row.param_sigma = np > 0 ? sig / np : 0.0;
    return_sum_ = 0.0;
    returns_ = falls_ = 0;
    if (result_.best_updates < 0 || row.score.success > result_.best.success) {
      result_.best = row.score;
      result_.best_actor = learner_.actor();
      result_.best_updates = u;
    }
    result_.log.push_back(row);
    if (on_row) on_row(row);
    if (opt_.stop_at_success > 0.0 && row.score.success >= opt_.stop_at_success) {
      result_.reached_target = true;
      result_.stop_reason = "reached the target success rate";
      return true;
    }
  }
  if (opt_.checkpoint_every > 0 && u % opt_.checkpoint_every == 0 && !checkpoint_file_.empty()) checkpoint_now();
  if (interrupted) {
    result_.interrupted = true;
    result_.stop_reason = "interrupted";
  } else if (out_of_updates) {
    result_.stop_reason = "update budget spent";
  } else if (out_of_time) {
    result_.stop_reason = "time budget spent";
  }
  return ending;
}

bool Trainer::update_phase(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                           const std::atomic<bool>* stop) {
  // Updates first: a run resumed from a checkpoint taken mid-round continues exactly where the
  // uninterrupted run would (a fresh run has nothing to update on until the warm-up is done).
  bool updated = false;
  while (can_update()) {
    learner_update();
    updated = true;
    if (after_update(evaluate, on_row, wall_time(), stop && stop->load())) return true;
  }
  // Budgets and Ctrl-C also apply during the warm-up (or to a resumed run whose budget is spent),
  // when there is no update to hang them on.
  const double t = wall_time();
  if (!updated && ((stop && stop->load()) || budget_spent(t))) {
    after_update(evaluate, on_row, t, stop && stop->load());
    return true;
  }
  return false;
}

void Trainer::lockstep_loop(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                            const std::atomic<bool>* stop) {
  // The units of a round walk together (on lanes, where they are on) and then go to the replay
  // in unit order, as if each had walked alone in turn: a unit's batch depends only on its own
  // state and the learner's networks, which no unit's batch changes within the round.
  UnitLanes lanes = make_unit_lanes(static_cast<int>(units_.size()));
  std::vector<InteractionUnit*> all;
  for (auto& u : units_) all.push_back(&u);
  std::vector<TransitionBatch> tbs(units_.size());
  std::vector<std::vector<EpisodeRecord>> eps(units_.size());
  for (;;) {
    if (update_phase(evaluate, on_row, stop)) return;
    for (std::size_t i = 0; i < units_.size(); ++i) {
      tbs[i].clear(learner_.obs_dim(), 1);
      eps[i].clear();
    }
    lanes.collect(all, opt_.unit_batch, tbs, eps);
    for (std::size_t i = 0; i < units_.size(); ++i) {
      prioritise_and_insert(i, tbs[i]);
      add_episodes(eps[i]);
      since_sync_[i] += opt_.unit_batch;
      if (since_sync_[i] >= opt_.sync_every) {
        units_[i].refresh(learner_.networks());
        since_sync_[i] = 0;
      }
    }
  }
}

void Trainer::threaded_loop(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                            const std::atomic<bool>* stop) {
  std::mutex mu;
  std::condition_variable cv;
  bool quit = false, pause = false;
  int paused = 0;
  int alive = static_cast<int>(units_.size());  // unit threads still running
  std::exception_ptr unit_error;                 // the first exception a unit thread threw
  std::atomic<long> updates{learner_.updates()};
  auto published = std::make_shared<const NetworkSnapshot>(learner_.networks());
  std::vector<EpisodeRecord> finished;
  const double slack = static_cast<double>(opt_.unit_batch) * static_cast<double>(units_.size());
  // Units may run ahead of the learner by at most `slack` transitions beyond what the
  // sample-to-insert limit has consumed, so neither side outruns the other.
  auto may_insert = [&] {
    return static_cast<double>(replay_->inserted()) <
           static_cast<double>(opt_.warmup) + static_cast<double>(updates.load()) / opt_.updates_per_insert + slack;
  };
  auto unit_loop = [&](std::size_t i) {
    TransitionBatch tb;
    std::vector<EpisodeRecord> eps;
    for (;;) {
      {
        std::unique_lock lk(mu);
        for (;;) {
          if (quit) return;
          if (pause) {
            ++paused;
            cv.notify_all();
            cv.wait(lk, [&] { return !pause || quit; });
            --paused;
            continue;
          }
          if (may_insert()) break;
          cv.wait(lk);
        }
      }
      collect_and_insert(i, tb, eps);
      std::shared_ptr<const NetworkSnapshot> snap;
      {
        std::lock_guard lk(mu);
        finished.insert(finished.end(), eps.begin(), eps.end());
        since_sync_[i] += opt_.unit_batch;
        if (since_sync_[i] >= opt_.sync_every) {
          snap = published;
          since_sync_[i] = 0;
        }
      }
      cv.notify_all();
      if (snap) units_[i].refresh(*snap);
    }
  };
  // A unit that throws (a diverged actor's NaN action, say) ends the run: the learner sees the
  // error at its next wait and rethrows it after every thread has been joined.
  auto unit_main = [&](std::size_t i) {
    try {
      unit_loop(i);
    } catch (...) {
      std::lock_guard lk(mu);
      if (!unit_error) unit_error = std::current_exception();
      quit = true;
    }
    {
      std::lock_guard lk(mu);
      --alive;
    }
    cv.notify_all();
  };
  std::vector<std::thread> threads;
  auto stop_units = [&] {
    {
      std::lock_guard lk(mu);
      quit = true;
    }
    cv.notify_all();
    for (auto& t : threads)
      if (t.joinable()) t.join();
  };
  auto with_units_paused = [&](const std::function<void()>& f) {
    std::unique_lock lk(mu);
    pause = true;
    cv.notify_all();
    cv.wait(lk, [&] { return paused == alive || unit_error; });
    if (unit_error) {
      pause = false;
      return;
    }
    try {
      f();
    } catch (...) {
      pause = false;
      throw;
    }
    pause = false;
    cv.notify_all();
  };
  const long publish_every = std::max<long>(1, std::lround(opt_.sync_every * opt_.updates_per_insert));
  try {
    for (std::size_t i = 0; i < units_.size(); ++i) threads.emplace_back(unit_main, i);
    for (;;) {
      {
        std::unique_lock lk(mu);
        cv.wait_for(lk, std::chrono::milliseconds(50), [&] { return can_update() || unit_error; });
        if (unit_error) break;
        add_episodes(finished);
        finished.clear();
      }
      if (!can_update()) {
        const double t = wall_time();
        const bool st = stop && stop->load();
        if (st || budget_spent(t)) {
          with_units_paused([&] { after_update(evaluate, on_row, t, st); });
          break;
        }
        continue;
      }
      learner_update();
      updates.store(learner_.updates());
      if (learner_.updates() % publish_every == 0) {
        auto snap = std::make_shared<const NetworkSnapshot>(learner_.networks());
        std::lock_guard lk(mu);
        published = std::move(snap);
      }
      cv.notify_all();
      const long u = learner_.updates();
      // Evaluations, checkpoints and the end read or write the units' state: pause them (they
      // would soon wait for the learner anyway, by the sample-to-insert limit).
      const double t = wall_time();
      const bool st = stop && stop->load();
      const bool due =
          (opt_.checkpoint_every > 0 && u % opt_.checkpoint_every == 0) || u % opt_.eval_every == 0 || st || budget_spent(t);
      bool done = false;
      if (due)
        with_units_paused([&] { done = after_update(evaluate, on_row, t, st); });
      else
        done = after_update(evaluate, on_row, t, st);
      if (done || unit_error) break;
    }
  } catch (...) {
    stop_units();
    throw;
  }
  stop_units();
  add_episodes(finished);
  if (unit_error) std::rethrow_exception(unit_error);
}

TrainingResult Trainer::run(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                            const std::atomic<bool>* stop) {
  start_ = now_seconds();
  if (shared() && channel_->rank() != 0) {
    serve_units();
    return result_;
  }
  if (shared()) {
    try {
      shared_lockstep_loop(evaluate, on_row, stop);
      if (!checkpoint_file_.empty()) checkpoint_now();
      await_round();  // the round walked while the last updates ran is not inserted
    } catch (...) {
      end_units();
      throw;
    }
    end_units();
  } else {
    if (opt_.threaded && units_.size() > 0)
      threaded_loop(evaluate, on_row, stop);
    else
      lockstep_loop(evaluate, on_row, stop);
    if (!checkpoint_file_.empty()) write_checkpoint();
  }
  wall_offset_ = wall_time();
  start_ = now_seconds();
  return result_;
}

// ---- across processes ----------------------------------------------------------------------------

void Trainer::set_channel(MessageChannel* channel, int unit_threads) {
  channel_ = channel;
  unit_threads_ = unit_threads;
  // A process that only walks units never holds the replay: one slot instead of the capacity
  // (60 MB at the default million transitions, on every rank of every node).
  if (shared() && channel_->rank() != 0) {
    ReplayOptions none = opt_.replay;
    none.capacity = 1;
    replay_ = std::make_unique<ReplayBuffer>(learner_.obs_dim(), 1, none);
  }
}

double Trainer::unit_sigma(std::size_t i) const {
  return shared() && i < remote_sigma_.size() ? remote_sigma_[i] : units_[i].parameter_sigma();
}

// The lock-step loop of process 0, with each round's unit batches walked on the other processes.
// A round of the single-process loop is: updates (U_r), the units' batches (C_r), their insertion
// (I_r), the refreshes of the units due one (R_r, with the networks after U_r). C_r needs only
// R_(r-1), and U_r only I_(r-1), so the other processes walk C_r while process 0 learns U_r: a
// round's message carries R_(r-1) (its flags and, if a unit refreshes, the networks) and starts
// C_r; the batches are inserted in unit order after U_r. The same updates, inserts and refreshes
// in the same order: the same run. A checkpoint during U_r (or at its end) takes the units as
// they were before C_r, which the other processes keep for it.
void Trainer::shared_lockstep_loop(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                                   const std::atomic<bool>* stop) {
  const int np = channel_->processes();
  const std::size_t nu = units_.size();
  remote_sigma_.assign(nu, 0.0);
  for (std::size_t i = 0; i < nu; ++i) remote_sigma_[i] = units_[i].parameter_sigma();
  // Every process starts from process 0's units (fresh, or as the checkpoint left them).
  for (int r = 1; r < np; ++r) {
    std::ostringstream os(std::ios::binary);
    os.put(kStart);
    for (std::size_t i : units_of(r, np, nu)) units_[i].save(os);
    channel_->send(r, os.str());
  }
  std::vector<char> due(nu, 0);  // R_(r-1): the units that refresh before C_r
  TransitionBatch tb;
  std::vector<EpisodeRecord> eps;
  for (;;) {
    std::ostringstream cmd(std::ios::binary);
    cmd.put(kRound);
    bool refresh = false;
    {
      SectionWriter w("RND.");
      for (std::size_t i = 0; i < nu; ++i) {
        w.flag(due[i] != 0);
        refresh = refresh || due[i];
      }
      w.pod(static_cast<std::int64_t>(learner_.updates()));
      w.write_to(cmd);
    }
    if (refresh) learner_.networks().save(cmd);
    const std::string round = cmd.str();
    for (int r = 1; r < np; ++r) channel_->send(r, round);
    round_pending_ = true;
    if (update_phase(evaluate, on_row, stop)) return;
    await_round();
    std::vector<std::istringstream> in;
    for (int r = 0; r < np; ++r) in.emplace_back(round_replies_[static_cast<std::size_t>(r)], std::ios::binary);
    for (int r = 1; r < np; ++r) in[static_cast<std::size_t>(r)].get();  // kBatches, checked by await_round
    for (std::size_t i = 0; i < nu; ++i) {
      remote_sigma_[i] = read_round(in[static_cast<std::size_t>(unit_owner(i, np))], tb, eps);
      insert(tb);
      add_episodes(eps);
      since_sync_[i] += opt_.unit_batch;
      due[i] = since_sync_[i] >= opt_.sync_every ? 1 : 0;
      if (due[i]) since_sync_[i] = 0;
    }
  }
}

void Trainer::await_round() {
  if (!round_pending_) return;
  round_pending_ = false;
  const int np = channel_->processes();
  round_replies_.assign(static_cast<std::size_t>(np), std::string());
  for (int r = 1; r < np; ++r) {
    std::string& b = round_replies_[static_cast<std::size_t>(r)];
    b = channel_->receive(r);
    if (!b.empty() && b[0] == kFailed) throw std::runtime_error("rank " + std::to_string(r) + ": " + b.substr(1));
    if (b.empty() || b[0] != kBatches) throw std::logic_error("rank " + std::to_string(r) + " answered a round with another reply");
  }
}

// A process other than 0: walks its units' rounds until process 0 ends the run.
void Trainer::serve_units() {
  const int me = channel_->rank(), np = channel_->processes();
  const std::vector<std::size_t> mine = units_of(me, np, units_.size());
  std::vector<TransitionBatch> tbs(mine.size());
  std::vector<std::vector<EpisodeRecord>> eps(mine.size());
  std::vector<InteractionUnit*> ptrs;
  for (std::size_t i : mine) ptrs.push_back(&units_[i]);
  // On the scalar path each unit is a group of its own; on lanes, one group per thread.
  const std::size_t n_groups =
      lockstep_unit_lanes() == 1 ? mine.size()
                                 : std::min(mine.size(), static_cast<std::size_t>(resolve_threads(unit_threads_)));
  std::vector<std::pair<std::size_t, std::size_t>> groups;  // [first, last) into mine
  std::vector<UnitLanes> group_lanes;
  for (std::size_t g = 0; g < n_groups; ++g) {
    groups.emplace_back(g * mine.size() / n_groups, (g + 1) * mine.size() / n_groups);
    group_lanes.push_back(make_unit_lanes(static_cast<int>(groups.back().second - groups.back().first)));
  }
  NetworkSnapshot nets;
  auto states = [&] {
    std::ostringstream os(std::ios::binary);
    os.put(kStates);
    for (std::size_t i : mine) units_[i].save(os);
    return os.str();
  };
  std::string before;  // the units' state before the round last walked (a checkpoint's)
  for (;;) {
    std::istringstream is(channel_->receive(0), std::ios::binary);
    const int kind = is.get();
    if (kind == kEnd) return;
    if (kind == kStart) {
      for (std::size_t i : mine) units_[i].load(is);
      before.clear();
      continue;
    }
    if (kind == kFetch) {
      channel_->send(0, before.empty() ? states() : before);
      continue;
    }
    if (kind != kRound) throw std::logic_error("unexpected command from rank 0");
    std::vector<char> due(units_.size(), 0);
    bool refresh = false;
    {
      SectionReader r(is, "RND.");
      for (auto& d : due) {
        d = r.flag() ? 1 : 0;
        refresh = refresh || d;
      }
      nets.version = static_cast<long>(r.pod<std::int64_t>());
      r.finish();
    }
    if (refresh) nets.load(is);
    for (std::size_t i : mine)
      if (due[i]) units_[i].refresh(nets);
    before = states();
    std::string error;
    try {
      // Groups of this process's units, one per thread, each walking together as lockstep_loop's
      // round does (a unit's batch is the same in any group, so the run is the single process's).
      parallel_for(static_cast<long>(groups.size()), ParallelOptions{unit_threads_, nullptr}, [&](long g) {
        const auto [first, last] = groups[static_cast<std::size_t>(g)];
        for (std::size_t k = first; k < last; ++k) {
          tbs[k].clear(learner_.obs_dim(), 1);
          eps[k].clear();
        }
        const std::span<InteractionUnit* const> us(ptrs.data() + first, last - first);
        group_lanes[static_cast<std::size_t>(g)].collect(us, opt_.unit_batch, std::span(tbs).subspan(first, last - first),
                                                         std::span(eps).subspan(first, last - first));
        for (std::size_t k = first; k < last; ++k)
          if (opt_.unit_priorities) units_[mine[k]].compute_priorities(tbs[k]);
      });
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::ostringstream out(std::ios::binary);
    if (!error.empty()) {
      out.put(kFailed);
      out << error;
    } else {
      out.put(kBatches);
      for (std::size_t k = 0; k < mine.size(); ++k) write_round(out, tbs[k], eps[k], units_[mine[k]].parameter_sigma());
    }
    channel_->send(0, out.str());  // after a failure, process 0 ends the run
  }
}

void Trainer::fetch_units() {
  await_round();  // the replies to the round under way come first
  const int np = channel_->processes();
  const std::string cmd(1, kFetch);
  for (int r = 1; r < np; ++r) channel_->send(r, cmd);
  for (int r = 1; r < np; ++r) {
    std::istringstream is(channel_->receive(r), std::ios::binary);
    if (is.get() != kStates) throw std::logic_error("rank " + std::to_string(r) + " did not send its units' state");
    for (std::size_t i : units_of(r, np, units_.size())) units_[i].load(is);
  }
}

void Trainer::end_units() {
  const std::string cmd(1, kEnd);
  for (int r = 1; r < channel_->processes(); ++r) {
    try {
      channel_->send(r, cmd);
    } catch (const std::exception&) {  // a lost rank: the others still end
    }
  }
}

void Trainer::checkpoint_now() {
  if (shared()) fetch_units();
  write_checkpoint();
}

}  // namespace saunter::learn
