#pragma once
/// What a training run is built on, made once per run: the model, the passive gaits the episodes
/// start around (and the Table 3 starts), the evaluation set and its evaluator, and the policy file
/// an actor becomes.
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/analysis/first_passage_estimate.hpp"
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
  /// Scores an actor on the validation set (what the trainer selects the best policy by).
  learn::Evaluator evaluator() const;
  /// Scores an actor on the evaluation set (reported beside the validation score, never used to select).
  learn::EvaluationScore score_on_evaluation_set(const learn::Mlp& actor) const;
  /// The mean first-passage time of `actor` on the run's rough ground (docs/metastability.md):
  /// `walks` walks from the passive period-1 gait nearest `slope` (nearest_anchor), each on its
  /// own stream of the terrain seed, until it falls or walks `max_steps`. Call only on rough
  /// ground; the same for any threads or lanes.
  analysis::FirstPassageEstimate first_passage(const learn::Mlp& actor, double slope, long walks, long max_steps) const;
  /// The passive gait of the episodes' anchors (every 0.005 rad of the training range) nearest `slope`.
  const learn::StartAnchor& nearest_anchor(double slope) const;
  /// The actor as a policy file for this model and environment, with the training record.
  PolicyNetwork to_policy(const learn::Mlp& actor, nlohmann::json training) const;
  const analysis::EvaluationSet& evaluation_set() const { return set_; }
  const analysis::EvaluationSet& validation_set() const { return validation_; }
  const ModelPtr& model() const { return model_; }
  const TrainingSpec& spec() const { return spec_; }

 private:
  TrainingSpec spec_;
  ModelPtr model_;
  std::vector<learn::StartAnchor> anchors_;
  std::vector<learn::StartState> fixed_;
  analysis::EvaluationSet set_, validation_;
  learn::EvaluationScore score(const analysis::EvaluationSet& set, const learn::Mlp& actor) const;
  IntegratorOptions iopt_;
  std::shared_ptr<learn::WalkingEnv> prototype_env_;  // for the normalisation of the policy file
};

/// How the policies of a finished run score: the best (selected on the validation set) and the
/// final one, each on the validation and the evaluation set.
struct TrainingScores {
  learn::EvaluationScore best_validation, best_evaluation, final_validation, final_evaluation;
  long best_updates = -1, final_updates = 0;
};
/// Scores `result`'s best actor and `final_actor` (the learner's at the end) on both sets.
TrainingScores score_training(const LearningSetup& setup, const learn::TrainingResult& result,
                              const learn::Mlp& final_actor);

/// The `training` record of a policy file written by a run (docs/policy-format.md).
nlohmann::json training_record(const TrainingSpec& spec, const learn::TrainingResult& result, const TrainingScores& scores,
                               long env_steps, const std::string& command_line);

}  // namespace saunter::app
