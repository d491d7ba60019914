#pragma once
/// The walking MDP (docs/learning.md, "The walking MDP"): one decision per step. At each heel
/// strike the agent sees the section state and the slope, normalised, and picks the hip torque held
/// over the coming step; the reward favours survival and period-1 convergence at a small torque cost.
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/learn/seed_sequence.hpp"
#include "saunter/model/fall_reason.hpp"
#include "saunter/model/walker_model.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/integrator_options.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/sim/terrain.hpp"

namespace saunter::learn {

/// r_k = alive_bonus - convergence_weight * |(s_{k+1} - s_k) .* input_scale|
///       - torque_weight * (u / u_max)^2 for a step that walked; -fall_penalty for a step that fell.
/// The distance is measured in normalised coordinates (state_scale = 1 / input_scale), so every
/// coordinate counts alike; it is the norm, not its square, so that small residual oscillations
/// still cost something and the agent is paid for settling, not only for surviving. Defaults and
/// their reasons: docs/learning.md (in short: any persistent walk on the training slopes, even the
/// passive period-2 gait at 0.16, earns more than a fall).
struct RewardOptions {
  double alive_bonus = 1.0;          ///< per walked step, >= 0
  double convergence_weight = 0.5;   ///< on the normalised step-to-step change, >= 0
  double torque_weight = 0.1;       ///< on (u / u_max)^2, >= 0
  double fall_penalty = 10.0;       ///< reward of the step that fell is -fall_penalty, >= 0
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// A passive period-1 gait at `slope` [rad]: the centre of the perturbed starts near that slope.
struct StartAnchor {
  double slope = 0.0;
  StateVector gait;  ///< section state
};

/// A fixed start (e.g. seed Table 3 state a or b), taken as it is, at its own slope [rad].
struct StartState {
  std::string label;
  double slope = 0.0;
  StateVector state;  ///< section state
};

/// The integrator settings of the environment: the fast path at rtol 1e-8, atol 1e-10 (at most a
/// few 1e-6 error per step on the section state, far below the 1e-3 convergence tolerance of the
/// evaluation; a third cheaper than rtol 1e-10; docs/learning.md).
IntegratorOptions learning_integrator_options();

struct WalkingEnvOptions {
  double slope_min = 0.02, slope_max = 0.16;  ///< training slopes [rad], sampled uniformly
  int max_steps = 100;                        ///< episode bound (truncation, not a terminal), >= 1
  double u_max = 0.5;                         ///< |u| <= u_max [N m] (docs/learning.md for why 0.5)
  double perturbation = 0.2;                  ///< relative, per coordinate, uniform in [-p, p], in [0, 1)
  double fixed_start_probability = 0.1;       ///< share of episodes from a fixed start, in [0, 1]
  int max_start_attempts = 50;                ///< draws before reset() gives up, >= 1
  RewardOptions reward;
  IntegratorOptions integrator = learning_integrator_options();
  /// The ground (docs/metastability.md, "train"). Flat (the default): every step of an episode at
  /// its slope. Otherwise the episode's slope is the terrain's mean (unless the terrain gives its
  /// own mean, or is uniform or a profile) and each step's slope comes from the episode's
  /// TerrainStream(terrain, slope, terrain_seed, id), the id drawn from the reset's generator.
  Terrain terrain;
  std::uint64_t terrain_seed = 1;  ///< of the step slopes
  bool preview = true;             ///< the observed slope: the coming step's (true) or the terrain's mean
  /// Throws std::invalid_argument naming the bad field and its allowed range (OptionError("steps")
  /// for a terrain profile that does not wrap and is shorter than max_steps + 1).
  void validate() const;
};

/// One episode at a time; per-thread (it owns its step map). reset() then step() until the step
/// reports `fell` or `truncated`; step() after that without reset() is a logic error.
class WalkingEnv {
 public:
  /// Throws std::invalid_argument if the options are bad, the model has no actuator, there are no
  /// anchors, or an anchor or fixed start has the wrong dimension or cannot start a step. With no
  /// fixed starts every episode starts from an anchor.
  WalkingEnv(ModelPtr model, std::vector<StartAnchor> anchors, std::vector<StartState> fixed_starts,
             WalkingEnvOptions opt = {});

  const WalkingEnvOptions& options() const { return opt_; }
  const WalkerModel& model() const { return map_.model(); }
  const ModelPtr& model_ptr() const { return map_.model_ptr(); }
  /// Whether the ground is rough (options().terrain not flat).
  bool rough() const { return !opt_.terrain.flat(); }
  /// Section dimension + 1 (the slope).
  int observation_dim() const { return static_cast<int>(offset_.size()); }
  /// Normalised observation = (x - offset) .* scale with x = (section..., slope): fixed from the
  /// starts the environment can produce, so they map into about [-1, 1]. These go into the policy file.
  const Eigen::VectorXd& input_offset() const { return offset_; }
  const Eigen::VectorXd& input_scale() const { return scale_; }
  /// The model's section names, then "slope" (PolicyNetwork::inputs).
  std::vector<std::string> input_names() const;
  /// Writes the normalised observation of (section, slope) into `obs` (observation_dim() entries).
  void normalise(const StateVector& section, double slope, Eigen::Ref<Eigen::VectorXf> obs) const;

  /// Starts an episode: with probability fixed_start_probability one of the fixed starts (chosen
  /// uniformly), otherwise a slope uniform in [slope_min, slope_max], the gait of the anchor of
  /// nearest slope and a relative perturbation of each coordinate, uniform in [-p, p]. Draws that
  /// cannot start a step, or from which the first step falls with every one of u = 0, +u_max and
  /// -u_max, are drawn again (at most max_start_attempts draws; then the anchor gait itself is used).
  /// On rough ground the first draw of `rng` is the id of the episode's slope stream (flat ground
  /// draws nothing more than before), and the viability is that of the first step on its own slope.
  /// Writes the first observation into `obs`.
  void reset(Rng& rng, Eigen::Ref<Eigen::VectorXf> obs);

  struct Step {
    double reward = 0.0;
    bool fell = false;       ///< terminal: the walker fell in this step
    bool truncated = false;  ///< max_steps reached without a fall (not a terminal: bootstrap)
    FallReason reason = FallReason::none;
    double u = 0.0;          ///< the torque applied (the action clamped to [-u_max, u_max]) [N m]
    double change = 0.0;     ///< |(s_{k+1} - s_k) .* input_scale| (0 if fell)
    double duration = 0.0;   ///< step period [s]
  };
  /// Applies torque u [N m] (clamped to [-u_max, u_max]; must be finite) over one step and writes
  /// the observation after it into `next_obs` (after a fall: that of the last valid state, which a
  /// trainer must not bootstrap from). Allocates nothing.
  Step step(double u, Eigen::Ref<Eigen::VectorXf> next_obs);

  /// step() in two halves, for walkers stepped elsewhere (on SIMD lanes with other units' walkers,
  /// learn::UnitLanes): begin_step checks and clamps u as step() does and gives the step's start
  /// (the full state, the slope, this environment's torque controller and the step's index);
  /// finish_step takes that step's result, as StepMap::step_from_state gives it, and does the rest
  /// of step(). step(u, obs) is finish_step(walk(begin_step(u)), obs).
  LaneStart begin_step(double u);
  Step finish_step(const StepResult& r, Eigen::Ref<Eigen::VectorXf> next_obs);
  /// The step begun by begin_step, on this environment's own step map (the scalar path).
  StepResult walk(const LaneStart& start);

  /// The slope of the coming step [rad] (flat ground: the episode's).
  double slope() const { return slope_; }
  /// The episode's slope [rad]: the terrain's mean on rough ground (before resolve()).
  double episode_slope() const { return mean_; }
  /// Section state at the current step start.
  const StateVector& section() const { return section_; }
  /// Steps taken in this episode.
  int steps() const { return steps_; }
  /// Whether the episode has ended (fell or truncated).
  bool done() const { return done_; }
  /// The fixed start of this episode, or -1 if it started from an anchor.
  int fixed_start_index() const { return fixed_index_; }

  /// The episode in progress (slope, section state, step count; on rough ground also the episode's
  /// slope, its stream id and the slopes drawn, from which the stream is rebuilt) as the checkpoint section WENV;
  /// load() restores it into an environment built with the same model, anchors and options, and
  /// throws std::invalid_argument naming the section on a truncated, corrupt or foreign stream.
  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  // Whether a walk can start at (s, slope) and survive its first step with some torque in {0, +-u_max}.
  bool viable_start(const StateVector& s, double slope);
  void start_at(const StateVector& s, double slope, Eigen::Ref<Eigen::VectorXf> obs);
  // Lays the episode's ground at slope `mean` [rad] and gives the first step's slope (flat: mean).
  double begin_ground(double mean);
  // The slope the observation holds: the coming step's, or without preview the terrain's mean.
  double observed_slope() const { return rough() && !opt_.preview ? mean_seen_ : slope_; }
  // Throws std::invalid_argument unless `obs` has observation_dim() entries.
  void check_buffer(Eigen::Ref<Eigen::VectorXf> obs) const;

  WalkingEnvOptions opt_;
  std::vector<StartAnchor> anchors_;
  std::vector<StartState> fixed_;
  StepMap map_;
  ConstantTorqueController torque_{0.0};
  Eigen::VectorXd offset_, scale_;
  StateVector section_, state_;
  double slope_ = 0.0;
  int steps_ = 0;
  bool done_ = true;
  bool begun_ = false;  // begin_step was called, finish_step is due
  double u_ = 0.0;      // the torque of the step begun [N m]
  int fixed_index_ = -1;
  // Rough ground: the terrain as the options give it (shared by episodes it needs no resolve for),
  // the episode's (resolved at mean_; on the heap, so stream_ survives a move or copy), its stream.
  std::shared_ptr<const Terrain> base_ground_, ground_;
  std::optional<TerrainStream> stream_;
  std::uint64_t walk_ = 0;  // the stream id of the episode
  double mean_ = 0.0;       // the episode's slope [rad]
  double mean_seen_ = 0.0;  // the mean slope a walker without preview assumes [rad]
};

}  // namespace saunter::learn
