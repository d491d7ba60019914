#pragma once
/// What a training run is built on, made once per run: the model, the passive gaits the episodes
/// start around (and the Table 3 starts), the evaluation set and its evaluator, and the policy file
/// an actor becomes.
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/app/training_spec.hpp"
#include "saunter/control/policy_network.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/learn/walking_env.hpp"

namespace saunter::app {

class LearningSetup {
 public:
  /// `spec` must be resolved (TrainingSpec::resolved()).
  explicit LearningSetup(TrainingSpec spec);
  learn::WalkingEnv make_env() const;
  learn::Evaluator evaluator() const;
  /// The actor as a policy file for this model and environment, with the training record.
  PolicyNetwork to_policy(const learn::Mlp& actor, nlohmann::json training) const;
  const analysis::EvaluationSet& evaluation_set() const { return set_; }
  const ModelPtr& model() const { return model_; }
  const TrainingSpec& spec() const { return spec_; }

 private:
  TrainingSpec spec_;
  ModelPtr model_;
  std::vector<learn::StartAnchor> anchors_;
  std::vector<learn::StartState> fixed_;
  analysis::EvaluationSet set_;
  IntegratorOptions iopt_;
  std::shared_ptr<learn::WalkingEnv> prototype_env_;  // for the normalisation of the policy file
};

/// The `training` record of a policy file written by a run (docs/policy-format.md).
nlohmann::json training_record(const TrainingSpec& spec, const learn::TrainingResult& result, long env_steps,
                               const std::string& command_line);

}  // namespace saunter::app
