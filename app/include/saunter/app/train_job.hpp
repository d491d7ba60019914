#pragma once
/// Job `train`: DDPG with prioritized replay, or Ape-X DPG, on the walking MDP (docs/learning.md).
/// Writes the best policy (by evaluation success) and the learning curve; a stopped run still
/// writes them and leaves a checkpoint that a resumed run continues.
#include <functional>
#include <string>

#include "saunter/app/job_result.hpp"
#include "saunter/app/learning_setup.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/training_spec.hpp"
#include "saunter/control/policy_network.hpp"
#include "saunter/learn/trainer.hpp"

namespace saunter::app {

struct TrainOptions {
  TrainingSpec training;
  std::string out = "policy.json";  ///< best policy (saunter-policy JSON)
  std::string log = "curve.csv";    ///< learning curve CSV
  std::string checkpoint;           ///< checkpoint file (default: <out>.ckpt)
  /// Replace an existing policy, curve or checkpoint (a fresh run refuses to, unless it resumes).
  bool force = false;
  /// Called after each evaluation with the new learning-curve row (e.g. to print it).
  std::function<void(const learn::LogRow&)> on_row;

  /// Every option's range (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `train`, for every front end.
const OptionSpec<TrainOptions>& train_options_spec();

class TrainResult final : public JobResult {
 public:
  TrainOptions options;
  std::string checkpoint;        ///< resolved path
  std::string resume_hint;       ///< RunContext::resume_hint of the run
  learn::TrainingResult result;
  TrainingScores scores;         ///< best and final policy on the validation and evaluation sets
  long env_steps = 0;
  long evaluation_cases = 0;
  PolicyNetwork policy;          ///< the best actor as a policy file
  nlohmann::json curve_meta;

  bool complete() const override { return !result.interrupted; }
  bool reports_when_incomplete() const override { return true; }
  /// The learning curve (learning_curve_table) and the best policy (also for a stopped run).
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
  std::string interruption() const override;
};

TrainResult run_train(const TrainOptions& options, const RunContext& ctx);

/// The learning-curve CSV's columns, one row per evaluation: wall_time, env_steps, updates, episodes,
/// mean_return, fall_rate, success_rate, walked_rate, converged_rate, critic_loss, mean_q, param_sigma.
ResultTable learning_curve_table(const std::vector<learn::LogRow>& rows);

}  // namespace saunter::app
