#pragma once
// What `saunter train` and `saunter learning-study` share: the walking environment of each
// interaction unit (anchored on the passive gaits over the training slopes, plus the Table 3
// starts), the evaluation set, the evaluator, the trainer's flags and the policy file written.
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/learn/walking_env.hpp"

namespace saunter::cli {

/// The flags of a training run (everything but where the outputs go).
struct TrainingFlags {
  std::string model = "arc-foot";
  std::string algo = "ddpg";          ///< ddpg | apex
  std::string actors;                 ///< noise allocation (apex; default apex-4)
  std::string per = "on";
  std::uint64_t seed = 1;
  std::string budget = "10m";
  bool lockstep = false;
  int eval_threads = 2;
  double stop_at = 0.0;
  learn::TrainerOptions trainer;      ///< hyper-parameters (defaults set by finalize())
  std::optional<double> ratio;        ///< --ratio (default by algorithm)
  std::optional<int> unit_batch, sync_every;
  learn::WalkingEnvOptions env;
  analysis::EvaluationSetOptions eval;

  void add_to(CLI::App& app);
  /// Applies --algo/--actors/--per/--budget/--seed to `trainer`; throws std::invalid_argument.
  void finalize();
  /// The parameters that define the run (for meta.json, the policy file and checkpoint identity).
  nlohmann::json describe() const;
};

/// Model, anchors, fixed starts, evaluation set: built once per run.
class LearningSetup {
 public:
  explicit LearningSetup(const TrainingFlags& flags);
  learn::WalkingEnv make_env() const;
  learn::Evaluator evaluator() const;
  /// The actor as a policy file for this model and environment, with the training record.
  PolicyNetwork to_policy(const learn::Mlp& actor, nlohmann::json training) const;
  const analysis::EvaluationSet& evaluation_set() const { return set_; }
  const ModelPtr& model() const { return model_; }

 private:
  const TrainingFlags& flags_;
  ModelPtr model_;
  std::vector<learn::StartAnchor> anchors_;
  std::vector<learn::StartState> fixed_;
  analysis::EvaluationSet set_;
  IntegratorOptions iopt_;
  std::shared_ptr<learn::WalkingEnv> prototype_env_;  // for the normalisation of the policy file
};

/// The `training` record of a policy file written by a run (docs/policy-format.md).
nlohmann::json training_record(const TrainingFlags& flags, const learn::TrainingResult& result, long env_steps);

/// "10m", "90s", "1.5h", "20000-updates" (or "20000updates") into the trainer's budget fields.
void parse_budget(const std::string& s, learn::TrainerOptions& opt);

}  // namespace saunter::cli
