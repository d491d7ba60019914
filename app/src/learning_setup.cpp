#include "saunter/app/learning_setup.hpp"

#include <cmath>

#include "saunter/analysis/gait_table.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::app {

nlohmann::json training_record(const TrainingSpec& spec, const learn::TrainingResult& res, long env_steps,
                               const std::string& command_line) {
  return {{"command", "train"},
          {"command_line", command_line},
          {"version", saunter_version()},
          {"seed", spec.seed},
          {"parameters", spec.describe()},
          {"updates", res.best_updates},
          {"env_steps", env_steps},
          {"evaluation",
           {{"success_rate", res.best.success}, {"walked_rate", res.best.walked}, {"converged_rate", res.best.converged}}},
          {"wall_time", res.log.empty() ? 0.0 : res.log.back().wall_time},
          {"stop_reason", res.stop_reason}};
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
  set_ = analysis::build_evaluation_set(model_, iopt_, spec_.eval);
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

learn::Evaluator LearningSetup::evaluator() const {
  return [this](const learn::Mlp& actor) {
    auto policy = std::make_shared<const PolicyNetwork>(to_policy(actor, nlohmann::json::object()));
    const PolicyController ctl(policy, model_->section_names());
    const auto report = analysis::evaluate(set_, ctl, model_, iopt_, spec_.eval_threads);
    learn::EvaluationScore s;
    s.success = report.summary.success_rate;
    s.walked = report.summary.walked_rate;
    s.converged = report.summary.converged_rate;
    return s;
  };
}

}  // namespace saunter::app
