#include "saunter/app/learning_setup.hpp"

#include <cmath>

#include "saunter/analysis/gait_table.hpp"
#include "saunter/analysis/metastability_walks.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::app {

namespace {

nlohmann::json score_json(const learn::EvaluationScore& s) {
  return {{"success_rate", s.success}, {"walked_rate", s.walked}, {"converged_rate", s.converged}};
}

}  // namespace

TrainingScores score_training(const LearningSetup& setup, const learn::TrainingResult& result,
                              const learn::Mlp& final_actor) {
  TrainingScores t;
  t.best_updates = result.best_updates;
  t.best_validation = result.best;
  t.best_evaluation = setup.score_on_evaluation_set(result.best_actor);
  if (!result.log.empty()) {
    t.final_updates = result.log.back().updates;
    t.final_validation = result.log.back().score;
  }
  t.final_evaluation = setup.score_on_evaluation_set(final_actor);
  return t;
}

nlohmann::json training_record(const TrainingSpec& spec, const learn::TrainingResult& res, const TrainingScores& sc,
                               long env_steps, const std::string& command_line) {
  nlohmann::json j = {{"command", "train"},
                     {"command_line", command_line},
                     {"version", saunter_version()},
                     {"build", saunter_build()},
                     {"seed", spec.seed},
                     {"parameters", spec.describe()},
                     {"updates", res.best_updates},
                     {"env_steps", env_steps},
                     {"selected_by", "validation set (seed " + std::to_string(spec.validation_seed) + ")"},
                     {"validation", score_json(sc.best_validation)},
                     {"evaluation", score_json(sc.best_evaluation)},
                     {"final",
                      {{"updates", sc.final_updates},
                       {"validation", score_json(sc.final_validation)},
                       {"evaluation", score_json(sc.final_evaluation)}}},
                     {"wall_time", res.log.empty() ? 0.0 : res.log.back().wall_time},
                     {"stop_reason", res.stop_reason}};
  if (!spec.terrain.flat()) j["terrain"] = spec.terrain_json();  // flat: the record of before
  return j;
}

LearningSetup::LearningSetup(TrainingSpec spec) : spec_(std::move(spec)) {
  model_ = make_model(spec_.model);
  iopt_ = spec_.env.integrator;
  // Anchors every 0.005 rad over the training range: the perturbations centre on the nearest one.
  const learn::WalkingEnvOptions& env = spec_.env;
  const int n = std::max(2, static_cast<int>(std::lround((env.slope_max - env.slope_min) / 0.005)) + 1);
  const auto table = analysis::passive_gait_table(model_, analysis::slope_grid(env.slope_min, env.slope_max, n), iopt_);
  for (const auto& e : table)
    if (e.gait.size() > 0) anchors_.push_back({e.slope, e.gait});
  if (anchors_.empty())
    throw OptionError("model", spec_.model, "no passive period-1 gait over the training slopes to start episodes from");
  if (model_->name() == "arc-foot")
    for (const auto& t : table3_states())
      if (t.slope >= env.slope_min && t.slope <= env.slope_max) fixed_.push_back({t.name, t.slope, t.section});
  // On rough ground both sets walk on the run's terrain: success is walking every step.
  const analysis::WalkTerrain ground = spec_.terrain.walk_terrain();
  set_ = analysis::build_evaluation_set(model_, iopt_, spec_.eval, ground);
  analysis::EvaluationSetOptions v = spec_.eval;
  v.seed = spec_.validation_seed;
  validation_ = analysis::build_evaluation_set(model_, iopt_, v, ground);
  prototype_env_ = std::make_shared<learn::WalkingEnv>(make_env());
}

learn::WalkingEnv LearningSetup::make_env() const { return learn::WalkingEnv(model_, anchors_, fixed_, spec_.env); }

PolicyNetwork LearningSetup::to_policy(const learn::Mlp& actor, nlohmann::json training) const {
  PolicyNetwork p;
  p.model = model_->name();
  p.inputs = prototype_env_->input_names();
  p.input_offset = prototype_env_->input_offset();
  p.input_scale = prototype_env_->input_scale();
  p.layers = actor.to_layers();
  p.output_scale = spec_.env.u_max;
  p.u_max = spec_.env.u_max;
  p.training = std::move(training);
  p.validate();
  return p;
}

learn::EvaluationScore LearningSetup::score(const analysis::EvaluationSet& set, const learn::Mlp& actor) const {
  auto policy = std::make_shared<const PolicyNetwork>(to_policy(actor, nlohmann::json::object()));
  const PolicyController ctl(policy, model_->section_names());
  const auto report = analysis::evaluate(set, ctl, model_, iopt_, spec_.eval_threads, {}, spec_.eval_lanes);
  learn::EvaluationScore s;
  s.success = report.summary.success_rate;
  s.walked = report.summary.walked_rate;
  s.converged = report.summary.converged_rate;
  return s;
}

learn::Evaluator LearningSetup::evaluator() const {
  return [this](const learn::Mlp& actor) { return score(validation_, actor); };
}

learn::EvaluationScore LearningSetup::score_on_evaluation_set(const learn::Mlp& actor) const {
  return score(set_, actor);
}

const learn::StartAnchor& LearningSetup::nearest_anchor(double slope) const {
  const learn::StartAnchor* best = &anchors_.front();
  for (const auto& a : anchors_)
    if (std::abs(a.slope - slope) < std::abs(best->slope - slope)) best = &a;
  return *best;
}

analysis::FirstPassageEstimate LearningSetup::first_passage(const learn::Mlp& actor, double slope, long walks,
                                                           long max_steps) const {
  const learn::StartAnchor& at = nearest_anchor(slope);
  auto policy = std::make_shared<const PolicyNetwork>(to_policy(actor, nlohmann::json::object()));
  const Terrain ground = spec_.terrain.make(at.slope);
  const std::unique_ptr<Controller> ctl =
      spec_.terrain.controller_view(std::make_unique<PolicyController>(policy, model_->section_names()), ground, at.slope);
  analysis::MetastabilityWalkOptions w;
  w.walks = walks, w.max_steps = max_steps, w.seed = spec_.terrain.terrain_seed;
  w.threads = spec_.eval_threads, w.lanes = spec_.eval_lanes;
  return analysis::estimate_first_passage(analysis::metastability_walks(model_, iopt_, *ctl, at.gait, ground, at.slope, w));
}

}  // namespace saunter::app
