#pragma once
/// An Ape-X interaction unit (actor): its own walking environment, exploration noise, generator and
/// copy of the learner's networks. It plays episodes, folds rewards into n-step transitions, and
/// (Ape-X) computes their initial priorities with its copy of the networks before they are sent to
/// the shared replay.
#include <deque>
#include <iosfwd>
#include <memory>
#include <vector>

#include "saunter/learn/ddpg_learner.hpp"
#include "saunter/learn/exploration_noise.hpp"
#include "saunter/learn/walking_env.hpp"

namespace saunter::learn {

/// Transitions (columns) on their way to the replay.
struct TransitionBatch {
  Matrix obs, action, next_obs;
  Eigen::RowVectorXf reward, discount;
  Eigen::RowVectorXd td_errors;  ///< initial |TD errors| (empty: the replay gives max priority)
  int size() const { return static_cast<int>(obs.cols()); }
  void clear(int obs_dim, int action_dim);
  void push(const Eigen::VectorXf& o, float a, float r, const Eigen::VectorXf& next, float discount);
};

struct EpisodeRecord {
  double episode_return = 0.0;  ///< undiscounted sum of rewards
  int steps = 0;
  bool fell = false;
};

class InteractionUnit {
 public:
  /// `gamma`, `n_step`: the returns folded into each transition (reward = sum_k gamma^k r_k,
  /// discount = gamma^n, 0 after a fall). `computes_priorities`: whether compute_priorities() is
  /// used (Ape-X); without it refresh() copies only the actor (DDPG refreshes at every step).
  InteractionUnit(WalkingEnv env, const NoiseOptions& noise, double gamma, int n_step, std::uint64_t seed,
                  bool computes_priorities = true);

  /// Take the learner's networks (a new parameter-noise perturbation is drawn at the next episode).
  void refresh(const NetworkSnapshot& nets);
  /// Play `steps` environment steps, appending finished n-step transitions to `out` (which is not
  /// cleared) and finished episodes to `episodes`.
  void collect(int steps, TransitionBatch& out, std::vector<EpisodeRecord>& episodes);
  /// One step of collect() in two halves, for units whose walkers are stepped together
  /// (UnitLanes): begin_step starts an episode if one is due, picks the action and gives the step's
  /// start; finish_step takes its result (as WalkingEnv::walk gives it) and does the rest.
  LaneStart begin_step();
  void finish_step(const StepResult& r, TransitionBatch& out, std::vector<EpisodeRecord>& episodes);
  const WalkingEnv& env() const { return env_; }
  /// Fill out.td_errors with |TD errors| under this unit's copy of the networks.
  void compute_priorities(TransitionBatch& out);

  const NoiseOptions& noise() const { return noise_opt_; }
  double parameter_sigma() const { return param_noise_.sigma(); }
  double last_action_distance() const { return last_distance_; }
  long steps_taken() const { return steps_taken_; }
  const NetworkSnapshot& networks() const { return nets_; }

  /// Everything needed to continue exactly: generator, noise, episode in progress, networks.
  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  struct Pending {
    Eigen::VectorXf obs;
    float action = 0.0f;
    float reward = 0.0f;
  };
  void begin_episode();
  void flush(bool all, bool fell, TransitionBatch& out);
  float act();

  WalkingEnv env_;
  NoiseOptions noise_opt_;
  ActionNoise action_noise_;
  ParameterNoise param_noise_;
  double gamma_;
  int n_step_;
  bool computes_priorities_;
  Rng rng_;
  NetworkSnapshot nets_;
  Mlp perturbed_;
  MlpWorkspace ws_;
  float action_ = 0.0f;  // of the step begun
  Eigen::VectorXf obs_, next_obs_;
  Matrix obs_col_;
  std::deque<Pending> pending_;
  std::vector<Eigen::VectorXf> episode_obs_;  // parameter noise measures its action distance on these
  bool need_reset_ = true;
  EpisodeRecord current_;
  double last_distance_ = 0.0;
  long steps_taken_ = 0;
};

}  // namespace saunter::learn
