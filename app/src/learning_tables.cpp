// The learning jobs' CSVs as tables (app::ResultTable): train's learning curve, and the learning
// study's summary (one row per run) and curves (every run's curve, one after another).
#include <cmath>

#include "saunter/app/learning_study_job.hpp"
#include "saunter/app/train_job.hpp"

namespace saunter::app {

ResultTable learning_curve_table(const std::vector<learn::LogRow>& rows) {
  std::vector<double> wall, ret, fall, success, walked, converged, loss, q, actor_grad, critic_grad, td, sigma;
  std::vector<long> steps, updates, episodes;
  for (const auto& r : rows) {
    wall.push_back(r.wall_time);
    steps.push_back(r.env_steps);
    updates.push_back(r.updates);
    episodes.push_back(r.episodes);
    ret.push_back(r.mean_return);
    fall.push_back(r.fall_rate);
    success.push_back(r.score.success);
    walked.push_back(r.score.walked);
    converged.push_back(r.score.converged);
    loss.push_back(r.critic_loss);
    q.push_back(r.mean_q);
    actor_grad.push_back(r.actor_grad_norm);
    critic_grad.push_back(r.critic_grad_norm);
    td.push_back(r.mean_abs_td);
    sigma.push_back(r.param_sigma);
  }
  ResultTable t;
  t.add("wall_time", std::move(wall));
  t.add("env_steps", std::move(steps));
  t.add("updates", std::move(updates));
  t.add("episodes", std::move(episodes));
  t.add("mean_return", std::move(ret));
  t.add("fall_rate", std::move(fall));
  t.add("success_rate", std::move(success));
  t.add("walked_rate", std::move(walked));
  t.add("converged_rate", std::move(converged));
  t.add("critic_loss", std::move(loss));
  t.add("mean_q", std::move(q));
  t.add("actor_grad_norm", std::move(actor_grad));
  t.add("critic_grad_norm", std::move(critic_grad));
  t.add("mean_abs_td", std::move(td));
  t.add("param_sigma", std::move(sigma));
  return t;
}

ResultTable LearningStudyResult::summary_table() const {
  std::vector<std::string> preset;
  std::vector<long> seed, reached;
  std::vector<double> to_time, to_updates, to_steps, best_validation, best_evaluation, final_validation,
      final_evaluation, wall, updates, steps, paper;
  for (const auto& x : runs) {
    preset.push_back(x.preset);
    seed.push_back(static_cast<long>(x.seed));
    reached.push_back(x.reached ? 1 : 0);
    to_time.push_back(x.time_to_threshold);
    to_updates.push_back(x.updates_to_threshold);
    to_steps.push_back(x.steps_to_threshold);
    best_validation.push_back(x.best_validation);
    best_evaluation.push_back(x.best_evaluation);
    final_validation.push_back(x.final_validation);
    final_evaluation.push_back(x.final_evaluation);
    wall.push_back(x.wall_time);
    updates.push_back(x.updates);
    steps.push_back(x.env_steps);
    paper.push_back(paper_hours(x.preset));
  }
  ResultTable t;
  t.add("preset", std::move(preset));
  t.add("seed", std::move(seed));
  t.add("reached", std::move(reached));
  t.add("time_to_threshold", std::move(to_time));
  t.add("updates_to_threshold", std::move(to_updates));
  t.add("steps_to_threshold", std::move(to_steps));
  t.add("best_validation_success", std::move(best_validation));
  t.add("best_evaluation_success", std::move(best_evaluation));
  t.add("final_validation_success", std::move(final_validation));
  t.add("final_evaluation_success", std::move(final_evaluation));
  t.add("wall_time", std::move(wall));
  t.add("updates", std::move(updates));
  t.add("env_steps", std::move(steps));
  t.add("paper_hours", std::move(paper));
  // On rough ground: the final policy's MFPT [steps] and its 95% Clopper-Pearson interval.
  if (!runs.empty() && runs.front().final_passage) {
    std::vector<double> mfpt, lo, hi;
    for (const auto& x : runs) {
      mfpt.push_back(x.final_passage ? x.final_passage->mfpt : NAN);
      lo.push_back(x.final_passage ? x.final_passage->mfpt_lo : NAN);
      hi.push_back(x.final_passage ? x.final_passage->mfpt_hi : NAN);
    }
    t.add("final_mfpt", std::move(mfpt));
    t.add("final_mfpt_lo", std::move(lo));
    t.add("final_mfpt_hi", std::move(hi));
  }
  return t;
}

ResultTable LearningStudyResult::curves_table() const {
  std::vector<std::string> preset;
  std::vector<long> seed;
  std::vector<learn::LogRow> rows;
  for (const auto& x : runs)
    for (const auto& row : x.curve) {
      preset.push_back(x.preset);
      seed.push_back(static_cast<long>(x.seed));
      rows.push_back(row);
    }
  // The curve's columns but the episodes (the nine of before in their order, then the learner's diagnostics).
  const ResultTable curve = learning_curve_table(rows);
  ResultTable t;
  t.add("preset", std::move(preset));
  t.add("seed", std::move(seed));
  for (const char* name : {"wall_time", "updates", "env_steps", "success_rate", "walked_rate", "converged_rate",
                           "mean_return", "fall_rate", "param_sigma", "critic_loss", "mean_q", "actor_grad_norm",
                           "critic_grad_norm", "mean_abs_td"})
    t.add(curve.column(name));
  return t;
}

}  // namespace saunter::app
