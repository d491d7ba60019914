#pragma once
/// The DDPG learner (Lillicrap et al. 2015): a deterministic actor mu(s) in [-1, 1] (tanh output),
/// a critic Q(s, a), their target copies (soft tau updates or hard copies every K updates), Adam on
/// both. One update takes a replay batch (n-step returns already folded into reward and discount by
/// the collectors) with importance weights, and returns |TD errors| for the replay priorities.
#include <iosfwd>
#include <vector>

#include "saunter/learn/adam.hpp"
#include "saunter/learn/mlp.hpp"
#include "saunter/learn/replay_buffer.hpp"

namespace saunter::learn {

struct DdpgOptions {
  std::vector<int> actor_hidden{64, 64};
  std::vector<int> critic_hidden{64, 64};
  bool actor_layer_norm = false;  ///< wanted by parameter-space noise (Plappert et al.)
  /// Actor step 2e-5: at 1e-4 (Lillicrap et al.'s) the success rate peaks after 2,000-4,000 updates
  /// and then falls as the actor follows the critic's errors along a plateau of equal return; over
  /// 20 seeds 2e-5 learns without that fall and ends higher (docs/learning.md, "The fall over training").
  AdamOptions actor_adam{2e-5, 0.9, 0.999, 1e-8, 0.0, 10.0};
  AdamOptions critic_adam{1e-3, 0.9, 0.999, 1e-8, 0.0, 10.0};
  /// Soft target update rate (used when hard_update_every == 0). 1.5e-4, not Lillicrap et al.'s 1e-3:
  /// at 1e-3 apex-6's median success over 20 seeds fell from 0.868 to 0.786 after its best; at
  /// 1.5e-4 every preset's median ends within 0.05 of its best, and higher (docs/learning.md,
  /// "apex-6 and the target networks").
  double tau = 1.5e-4;
  int hard_update_every = 0;   ///< > 0: copy the networks into the targets every K updates instead
  void validate() const;       ///< throws std::invalid_argument naming the field
};

/// The four networks an interaction unit needs for its own TD errors (Ape-X initial priorities).
struct NetworkSnapshot {
  Mlp actor, critic, target_actor, target_critic;
  long version = 0;  ///< learner updates when it was taken
  /// The four networks as checkpoint sections ACTR, CRIT, TACT, TCRT (not `version`, which
  /// checkpoints keep with their own counters).
  void save(std::ostream& os) const;
  void load(std::istream& is);  ///< throws std::invalid_argument naming the section on a corrupt stream
};

/// |TD error| of each transition (columns) under `nets`:
/// |reward + discount * Q'(s', mu'(s')) - Q(s, a)|.
Eigen::RowVectorXd td_errors(const NetworkSnapshot& nets, const Matrix& obs, const Matrix& action,
                             const Eigen::RowVectorXf& reward, const Matrix& next_obs,
                             const Eigen::RowVectorXf& discount, MlpWorkspace& ws);

struct UpdateStats {
  double critic_loss = 0.0;  ///< importance-weighted mean squared TD error
  double mean_q = 0.0;       ///< mean Q(s, a) over the batch
  double critic_grad_norm = 0.0, actor_grad_norm = 0.0;  ///< of the gradients, before the optimiser's clipping
  double mean_abs_td = 0.0;  ///< mean |Q(s, a) - y| over the batch (unweighted)
};

class DdpgLearner {
 public:
  DdpgLearner() = default;
  DdpgLearner(int obs_dim, int action_dim, const DdpgOptions& opt, Rng& rng);

  /// One critic and one actor step on `batch`; writes |TD errors| (before the step) to *td_abs.
  UpdateStats update(const ReplayBatch& batch, Eigen::RowVectorXd* td_abs = nullptr);

  const Mlp& actor() const { return nets_.actor; }
  const Mlp& critic() const { return nets_.critic; }
  const NetworkSnapshot& networks() const { return nets_; }
  long updates() const { return updates_; }
  const DdpgOptions& options() const { return opt_; }
  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }

  /// Checkpoint sections LRNR (dimensions, update count), the four networks, AOPT and COPT (the
  /// optimisers). load(): opt is the run's (not stored); throws std::invalid_argument naming the
  /// section on a truncated, corrupt or foreign stream.
  void save(std::ostream& os) const;
  static DdpgLearner load(std::istream& is, const DdpgOptions& opt);

 private:
  DdpgOptions opt_;
  int obs_dim_ = 0, action_dim_ = 0;
  NetworkSnapshot nets_;
  Adam actor_opt_, critic_opt_;
  long updates_ = 0;
  // Work buffers, reused across updates (the hot loop allocates nothing once warm).
  MlpWorkspace ws_target_actor_, ws_target_critic_, ws_critic_, ws_actor_, ws_critic_actor_;
  Matrix x_next_, x_, x_actor_, dq_, dx_, da_;
  Vector critic_grad_, actor_grad_;
};

}  // namespace saunter::learn
