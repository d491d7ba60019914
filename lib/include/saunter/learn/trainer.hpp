#pragma once
/// Training of a hip-torque policy: DDPG with (prioritized) replay, and Ape-X DPG with several
/// interaction units feeding one shared replay and one learner (Horgan et al. 2018). DDPG is the
/// special case of one unit with OU noise that steps once per update and leaves priorities to the
/// replay (new transitions get the maximum priority).
///
/// Two schedules. Lock-step: one thread runs the units in turn and the learner, every random stream
/// derived from the run seed, so a run is bit-identical for a seed and a checkpoint resumes it
/// exactly. Threaded (Ape-X only): each unit in its own thread, the learner in the calling thread;
/// a sample-to-insert limit (updates per inserted transition) throttles whichever side runs ahead,
/// so results depend on the configuration and the seed, and only slightly on scheduling.
///
/// Across processes (MPI ranks, set_channel): process 0 holds the learner and the replay, and the
/// units live on the other processes (unit i on process 1 + i mod (N - 1)), a process's units
/// walking on its threads. The schedule is lock-step, so the run is bit-identical to the
/// single-process lock-step run of the same options, for every N; checkpoints gather the units'
/// state on process 0, which alone reads and writes them.
#include <atomic>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saunter/learn/ddpg_learner.hpp"
#include "saunter/learn/interaction_unit.hpp"
#include "saunter/learn/replay_buffer.hpp"
#include "saunter/learn/unit_lanes.hpp"
#include "saunter/util/message_channel.hpp"

namespace saunter::learn {

struct TrainerOptions {
  DdpgOptions ddpg;
  ReplayOptions replay;
  std::vector<NoiseOptions> units{NoiseOptions{}};  ///< one entry per interaction unit
  bool unit_priorities = false;   ///< Ape-X: units compute initial priorities from n-step TD errors
  bool threaded = false;          ///< false: lock-step, deterministic
  int batch_size = 256;
  double gamma = 0.95;            ///< horizon ~20 steps: a bad torque shows within a few steps, and at 0.99 the critic diverged
  int n_step = 3;                 ///< n-step returns: at 1 the greedy policy's success swung between 0.2 and 1 (docs/learning.md)
  long warmup = 2000;             ///< transitions in the replay before the first update
  double beta0 = 0.4;             ///< importance exponent, annealed linearly to 1 ...
  long beta_anneal_updates = 100000;  ///< ... over this many updates
  double updates_per_insert = 1.0;    ///< sample-to-insert limit: learner updates per inserted transition
  int unit_batch = 1;             ///< environment steps a unit takes before sending its transitions
  /// SIMD lanes the units of a lock-step round (or of one process's thread) step their walkers on
  /// together (UnitLanes; 0: auto, 1: each unit alone, the scalar path). A run of one unit (DDPG)
  /// and the threaded schedule (each unit in its own thread) always step alone. Lanes round the
  /// step map differently from the scalar path, so a seed's run differs between 1 and the others,
  /// and is the same for every other value.
  int unit_lanes = 0;
  int sync_every = 1;             ///< unit steps between parameter refreshes from the learner (K)
  double max_seconds = 600.0;     ///< wall-time budget (0: none)
  long max_updates = 0;           ///< update budget (0: none); at least one budget must be set
  long eval_every = 5000;         ///< updates between evaluations (and log rows)
  double stop_at_success = 0.0;   ///< stop once an evaluation reaches this success rate (0: never)
  long checkpoint_every = 0;      ///< updates between checkpoints (0: only at the end / on interrupt)
  std::uint64_t seed = 1;
  void validate() const;          ///< throws std::invalid_argument naming the field
};

/// What the evaluator reports about a policy (fractions of the evaluation set).
struct EvaluationScore {
  double success = 0.0, walked = 0.0, converged = 0.0;
};
/// Scores the learner's actor; called in the learner's thread.
using Evaluator = std::function<EvaluationScore(const Mlp& actor)>;

/// One row of the learning curve.
struct LogRow {
  double wall_time = 0.0;   ///< [s] since the start of the run (summed over resumed segments)
  long env_steps = 0;
  long updates = 0;
  long episodes = 0;
  double mean_return = 0.0; ///< over the episodes finished since the previous row (NaN if none)
  double fall_rate = 0.0;   ///< share of those episodes that ended in a fall
  EvaluationScore score;
  /// The learner's last update before the row (UpdateStats): the diagnostics of training's
  /// stability (docs/learning.md, "The fall over training").
  double critic_loss = 0.0, mean_q = 0.0;
  double actor_grad_norm = 0.0, critic_grad_norm = 0.0, mean_abs_td = 0.0;
  double param_sigma = 0.0; ///< mean parameter-noise std over parameter-noise units (0 if none)
};

struct TrainingResult {
  std::vector<LogRow> log;
  Mlp best_actor;           ///< the actor with the highest evaluation success so far
  EvaluationScore best;
  long best_updates = -1;   ///< updates when the best was evaluated (-1: never evaluated)
  bool interrupted = false;
  bool reached_target = false;
  std::string stop_reason;
};

/// Makes the environment of unit i (each unit owns one).
using EnvFactory = std::function<WalkingEnv(int unit)>;

class Trainer {
 public:
  /// Throws std::invalid_argument on bad options.
  Trainer(TrainerOptions opt, const EnvFactory& make_env);
  ~Trainer();

  /// Train until a budget is spent, the target is reached, or *stop becomes true (then the state is
  /// checkpointed if a checkpoint file is set). on_row is called after each evaluation.
  TrainingResult run(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row = {},
                     const std::atomic<bool>* stop = nullptr);

  /// Checkpoint file written atomically every checkpoint_every updates and when run() returns.
  void set_checkpoint(std::filesystem::path file) { checkpoint_file_ = std::move(file); }
  /// Continue from a checkpoint written by a run with the same options (checked by `identity`).
  /// Throws std::invalid_argument in one line naming the file (and the section) if it cannot be read,
  /// is truncated, corrupt, of another format or of another run; the trainer must then not be run.
  void resume(const std::filesystem::path& file);
  /// The same from a stream holding a checkpoint's bytes; `name` stands for the file in messages.
  void resume(std::istream& is, const std::string& name);
  /// A string identifying the options that must match for a resume (stored in the checkpoint).
  void set_identity(std::string identity) { identity_ = std::move(identity); }
  /// Where the run began (the first segment's command line): stored in the checkpoint, and replaced
  /// by the stored one on resume, so a resumed run's outputs name the command that started it.
  void set_origin(std::string origin) { origin_ = std::move(origin); }
  const std::string& origin() const { return origin_; }

  /// Share the run with the other processes of `channel` (every process constructs the trainer
  /// with the same options and calls run(); only process 0 may resume, and its run() returns the
  /// result, the others' an empty one). `unit_threads`: threads a process walks its units on
  /// (0: all cores). A channel of one process changes nothing.
  void set_channel(MessageChannel* channel, int unit_threads = 0);
  /// The process that runs unit i when the run is shared over `processes` processes.
  static int unit_owner(std::size_t unit, int processes) {
    return processes <= 1 ? 0 : 1 + static_cast<int>(unit % static_cast<std::size_t>(processes - 1));
  }

  const DdpgLearner& learner() const { return learner_; }
  const ReplayBuffer& replay() const { return *replay_; }
  const TrainingResult& result() const { return result_; }
  long env_steps() const { return env_steps_; }

 private:
  struct Shared;
  void lockstep_loop(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                     const std::atomic<bool>* stop);
  void threaded_loop(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                     const std::atomic<bool>* stop);
  /// Whether the sample-to-insert limit (and the update budget) allow one more learner update.
  bool can_update() const;
  bool budget_spent(double now) const;
  /// The learner's updates of a lock-step round, as many as the limit allows, with evaluations,
  /// checkpoints and budgets after each; true when the run ends.
  bool update_phase(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                    const std::atomic<bool>* stop);
  void learner_update();
  /// Evaluate, log, checkpoint and test the budgets after an update; true to stop.
  bool after_update(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                    double now, bool stop_requested);
  /// Unit i plays one unit batch and sends it to the replay (thread-safe for distinct units).
  void collect_and_insert(std::size_t i, TransitionBatch& tb, std::vector<EpisodeRecord>& eps);
  /// Unit i's initial priorities for its batch (Ape-X), then the batch into the replay.
  void prioritise_and_insert(std::size_t i, TransitionBatch& tb);
  /// The lanes the units of a lock-step schedule step on: opt_.unit_lanes, or 1 for a single unit.
  int lockstep_unit_lanes() const { return units_.size() < 2 ? 1 : opt_.unit_lanes; }
  /// UnitLanes for groups of up to `group` of this run's units.
  UnitLanes make_unit_lanes(int group) const;
  /// One unit batch into the replay (and its steps into the count).
  void insert(const TransitionBatch& tb);
  void add_episodes(const std::vector<EpisodeRecord>& e);
  void write_checkpoint() const;
  /// write_checkpoint(), with the state of units on other processes fetched first.
  void checkpoint_now();
  double wall_time() const;
  // Across processes (set_channel): process 0's loop and the others' service of their units.
  bool shared() const { return channel_ && channel_->processes() > 1; }
  void shared_lockstep_loop(const Evaluator& evaluate, const std::function<void(const LogRow&)>& on_row,
                            const std::atomic<bool>* stop);
  void serve_units();
  /// Process 0: the other processes' replies to the round under way, if not yet taken.
  void await_round();
  void fetch_units();
  void end_units();
  double unit_sigma(std::size_t i) const;

  TrainerOptions opt_;
  MessageChannel* channel_ = nullptr;
  int unit_threads_ = 0;
  std::vector<double> remote_sigma_;  // process 0: each unit's parameter-noise sigma after its last batch
  bool round_pending_ = false;        // process 0: a round's batches are being walked elsewhere
  std::vector<std::string> round_replies_;
  DdpgLearner learner_;
  std::unique_ptr<ReplayBuffer> replay_;
  std::vector<InteractionUnit> units_;
  std::vector<long> since_sync_;  // unit steps since each unit's last parameter refresh
  Rng learner_rng_;
  ReplayBatch batch_;
  Eigen::RowVectorXd td_;
  UpdateStats last_stats_;
  std::atomic<long> env_steps_{0};
  long episodes_ = 0;
  double return_sum_ = 0.0;
  long returns_ = 0, falls_ = 0;
  double wall_offset_ = 0.0;
  double start_ = 0.0;
  TrainingResult result_;
  std::filesystem::path checkpoint_file_;
  std::string identity_;
  std::string origin_;
};

/// Units of a noise allocation: presets ddpg (1 OU), apex-2 (1 Gaussian + 1 OU), apex-4 (2 Gaussian +
/// 1 OU + 1 parameter), apex-6 (2 + 2 + 2) from the seed's Table 2, or a custom list such as
/// "gaussian:3,parameter:1". `base` supplies the noise scales. Throws std::invalid_argument.
std::vector<NoiseOptions> unit_allocation(const std::string& spec, const NoiseOptions& base = {});

}  // namespace saunter::learn
