#include "learning_setup.hpp"

#include <cmath>
#include <stdexcept>

#include "saunter/analysis/gait_table.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/learn/seed_sequence.hpp"

namespace saunter::cli {

void parse_budget(const std::string& s, learn::TrainerOptions& opt) {
  const std::string bad = "--budget '" + s + "': expected a wall time such as 10m, 90s, 1.5h, or N-updates such as 20000-updates";
  auto number = [&](const std::string& t) {
    try {
      std::size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size() || !(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(bad);
      return v;
    } catch (const std::exception&) {
      throw std::invalid_argument(bad);
    }
  };
  for (const std::string suffix : {"-updates", "updates"}) {
    if (s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const double n = number(s.substr(0, s.size() - suffix.size()));
      if (n != std::floor(n) || n > 1e12) throw std::invalid_argument(bad);
      opt.max_updates = static_cast<long>(n);
      opt.max_seconds = 0.0;
      return;
    }
  }
  if (s.empty()) throw std::invalid_argument(bad);
  const char unit = s.back();
  const double scale = unit == 's' ? 1.0 : unit == 'm' ? 60.0 : unit == 'h' ? 3600.0 : 0.0;
  if (scale == 0.0) throw std::invalid_argument(bad);
  opt.max_seconds = number(s.substr(0, s.size() - 1)) * scale;
  opt.max_updates = 0;
}

void TrainingFlags::add_to(CLI::App& app) {
  app.add_option("--model", model, "walker model (an actuated one)")->capture_default_str();
  app.add_option("--algo", algo, "ddpg (one OU unit, one update per step) or apex (Ape-X DPG)")
      ->check(CLI::IsMember({"ddpg", "apex"}))
      ->capture_default_str();
  app.add_option("--actors", actors,
                 "noise allocation: apex-2, apex-4 (apex default), apex-6, ddpg (ddpg default: one OU unit), "
                 "or e.g. gaussian:2,ou:1,parameter:1 (ddpg: one unit, e.g. gaussian:1)");
  app.add_option("--per", per, "prioritized replay (off: uniform, for ablations)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--seed", seed, "run seed (every random stream derives from it)")->capture_default_str();
  app.add_option("--budget", budget, "wall time (10m, 90s, 1.5h) or updates (20000-updates)")->capture_default_str();
  app.add_flag("--lockstep", lockstep, "apex: run the units and the learner in one thread, bit-identical for a seed");
  app.add_option("--stop-at", stop_at, "stop once the evaluation success rate reaches this (0: use the whole budget)")
      ->capture_default_str();
  app.add_option("--eval-threads", eval_threads, "threads of each evaluation")->capture_default_str();
  app.add_option("--eval-every", trainer.eval_every, "updates between evaluations (learning-curve rows)")->capture_default_str();
  app.add_option("--checkpoint-every", trainer.checkpoint_every, "updates between checkpoints (0: at the end only)")
      ->capture_default_str();
  app.add_option("--batch", trainer.batch_size, "minibatch size")->capture_default_str();
  app.add_option("--gamma", trainer.gamma, "discount")->capture_default_str();
  app.add_option("--n-step", trainer.n_step, "n-step returns")->capture_default_str();
  app.add_option("--warmup", trainer.warmup, "transitions before the first update")->capture_default_str();
  app.add_option("--replay-capacity", trainer.replay.capacity, "replay capacity (FIFO)")->capture_default_str();
  app.add_option("--alpha", trainer.replay.alpha, "priority exponent")->capture_default_str();
  app.add_option("--beta0", trainer.beta0, "initial importance exponent (annealed to 1)")->capture_default_str();
  app.add_option("--beta-updates", trainer.beta_anneal_updates, "updates over which beta reaches 1")->capture_default_str();
  app.add_option("--ratio", ratio,
                 "sample-to-insert limit: learner updates per inserted transition (default: 1 ddpg, 0.25 apex)");
  app.add_option("--unit-batch", unit_batch, "apex: steps a unit takes before sending (default 16)");
  app.add_option("--sync-every", sync_every, "apex: unit steps between parameter refreshes (default 64)");
  app.add_option("--actor-lr", trainer.ddpg.actor_adam.learning_rate, "actor learning rate")->capture_default_str();
  app.add_option("--critic-lr", trainer.ddpg.critic_adam.learning_rate, "critic learning rate")->capture_default_str();
  app.add_option("--tau", trainer.ddpg.tau, "soft target update rate")->capture_default_str();
  app.add_option("--hard-update", trainer.ddpg.hard_update_every, "copy targets every K updates instead (0: soft)")
      ->capture_default_str();
  app.add_option("--hidden", trainer.ddpg.actor_hidden, "hidden layer sizes of both networks")->expected(1, 8);
  app.add_option("--noise-sigma", trainer.units.front().sigma, "Gaussian std / OU diffusion (normalised action units)")
      ->capture_default_str();
  app.add_option("--param-target", trainer.units.front().param_target, "parameter noise: target action distance")
      ->capture_default_str();
  app.add_option("--u-max", env.u_max, "torque bound [N m]")->capture_default_str();
  app.add_option("--train-slope-min", env.slope_min, "training slopes, lower end [rad]")->capture_default_str();
  app.add_option("--train-slope-max", env.slope_max, "training slopes, upper end [rad]")->capture_default_str();
  app.add_option("--episode-steps", env.max_steps, "episode bound")->capture_default_str();
  app.add_option("--perturbation", env.perturbation, "relative start perturbation per coordinate")->capture_default_str();
  app.add_option("--alive-bonus", env.reward.alive_bonus, "reward per walked step")->capture_default_str();
  app.add_option("--convergence-weight", env.reward.convergence_weight, "weight of the step-to-step change")
      ->capture_default_str();
  app.add_option("--torque-weight", env.reward.torque_weight, "weight of (u/u_max)^2")->capture_default_str();
  app.add_option("--fall-penalty", env.reward.fall_penalty, "penalty of a fall")->capture_default_str();
  app.add_option("--eval-slopes", eval.slopes, "evaluation slopes over the training range")->capture_default_str();
  app.add_option("--eval-per-slope", eval.per_slope, "evaluation starts per slope")->capture_default_str();
  app.add_option("--eval-seed", eval.seed, "seed of the evaluation starts (fixed; not the run seed)")->capture_default_str();
  app.add_option("--eval-perturbation", eval.perturbation, "relative perturbation of the evaluation starts")
      ->capture_default_str();
}

void TrainingFlags::finalize() {
  const learn::NoiseOptions base = trainer.units.front();
  trainer.ddpg.critic_hidden = trainer.ddpg.actor_hidden;
  trainer.replay.prioritized = per == "on";
  trainer.seed = seed;
  trainer.stop_at_success = stop_at;
  parse_budget(budget, trainer);
  if (algo == "ddpg") {
    if (lockstep) throw std::invalid_argument("--lockstep is for --algo apex (ddpg is always single-threaded)");
    // One unit: OU by default (the seed's DDPG), or e.g. --actors gaussian:1 for Gaussian noise.
    trainer.units = learn::unit_allocation(actors.empty() ? "ddpg" : actors, base);
    if (trainer.units.size() != 1)
      throw std::invalid_argument("--actors '" + actors + "': ddpg has one unit (ou:1, gaussian:1 or parameter:1)");
    trainer.unit_priorities = false;
    trainer.threaded = false;
    // One step per update: the seed's DDPG. --ratio still sets the replay ratio.
    if ((unit_batch && *unit_batch != 1) || (sync_every && *sync_every != 1))
      throw std::invalid_argument("--unit-batch and --sync-every are for --algo apex (ddpg steps once per update)");
    trainer.unit_batch = 1;
    trainer.sync_every = 1;
    trainer.updates_per_insert = ratio.value_or(1.0);
  } else {
    trainer.units = learn::unit_allocation(actors.empty() ? "apex-4" : actors, base);
    trainer.unit_priorities = trainer.replay.prioritized;
    trainer.threaded = !lockstep;
    trainer.updates_per_insert = ratio.value_or(0.25);
    trainer.unit_batch = unit_batch.value_or(16);
    trainer.sync_every = sync_every.value_or(64);
  }
  for (const auto& u : trainer.units) trainer.ddpg.actor_layer_norm = trainer.ddpg.actor_layer_norm || u.kind == learn::NoiseKind::parameter;
  if (eval_threads < 1 || eval_threads > 64) throw std::invalid_argument("--eval-threads must be in [1, 64]");
  eval.slope_min = env.slope_min;
  eval.slope_max = env.slope_max;
  env.validate();
  eval.validate();
  trainer.validate();
}

nlohmann::json TrainingFlags::describe() const {
  nlohmann::json units = nlohmann::json::array();
  for (const auto& u : trainer.units)
    units.push_back({{"noise", learn::to_string(u.kind)}, {"sigma", u.sigma}, {"ou_theta", u.ou_theta},
                     {"param_target", u.param_target}});
  return {{"model", model},
          {"algo", algo},
          {"actors", actors.empty() ? (algo == "apex" ? "apex-4" : "ddpg") : actors},
          {"per", per},
          {"seed", seed},
          {"lockstep", algo == "ddpg" || lockstep},
          {"units", units},
          {"batch", trainer.batch_size},
          {"gamma", trainer.gamma},
          {"n_step", trainer.n_step},
          {"warmup", trainer.warmup},
          {"replay_capacity", trainer.replay.capacity},
          {"alpha", trainer.replay.alpha},
          {"beta0", trainer.beta0},
          {"beta_updates", trainer.beta_anneal_updates},
          {"updates_per_insert", trainer.updates_per_insert},
          {"unit_batch", trainer.unit_batch},
          {"sync_every", trainer.sync_every},
          {"hidden", trainer.ddpg.actor_hidden},
          {"actor_layer_norm", trainer.ddpg.actor_layer_norm},
          {"actor_lr", trainer.ddpg.actor_adam.learning_rate},
          {"critic_lr", trainer.ddpg.critic_adam.learning_rate},
          {"tau", trainer.ddpg.tau},
          {"hard_update", trainer.ddpg.hard_update_every},
          {"u_max", env.u_max},
          {"train_slopes", {env.slope_min, env.slope_max}},
          {"episode_steps", env.max_steps},
          {"perturbation", env.perturbation},
          {"reward",
           {{"alive_bonus", env.reward.alive_bonus},
            {"convergence_weight", env.reward.convergence_weight},
            {"torque_weight", env.reward.torque_weight},
            {"fall_penalty", env.reward.fall_penalty}}},
          {"evaluation",
           {{"slopes", eval.slopes}, {"per_slope", eval.per_slope}, {"seed", eval.seed}, {"perturbation", eval.perturbation}}}};
}

nlohmann::json training_record(const TrainingFlags& flags, const learn::TrainingResult& res, long env_steps) {
  return {{"command", command_line()},
          {"version", saunter_version()},
          {"seed", flags.seed},
          {"parameters", flags.describe()},
          {"updates", res.best_updates},
          {"env_steps", env_steps},
          {"evaluation",
           {{"success_rate", res.best.success}, {"walked_rate", res.best.walked}, {"converged_rate", res.best.converged}}},
          {"wall_time", res.log.empty() ? 0.0 : res.log.back().wall_time},
          {"stop_reason", res.stop_reason}};
}

LearningSetup::LearningSetup(const TrainingFlags& flags) : flags_(flags) {
  ModelOptions mo;
  mo.model = flags.model;
  model_ = mo.make();
  iopt_ = flags.env.integrator;
  // Anchors every 0.005 rad over the training range: the perturbations centre on the nearest one.
  const int n = std::max(2, static_cast<int>(std::lround((flags.env.slope_max - flags.env.slope_min) / 0.005)) + 1);
  const auto table = analysis::passive_gait_table(model_, analysis::slope_grid(flags.env.slope_min, flags.env.slope_max, n), iopt_);
  for (const auto& e : table)
    if (e.gait.size() > 0) anchors_.push_back({e.slope, e.gait});
  if (anchors_.empty())
    throw std::invalid_argument("--model " + flags.model + ": no passive period-1 gait over the training slopes to start episodes from");
  if (model_->name() == "arc-foot")
    for (const auto& t : table3_states())
      if (t.slope >= flags.env.slope_min && t.slope <= flags.env.slope_max) fixed_.push_back({t.name, t.slope, t.section});
  set_ = analysis::build_evaluation_set(model_, iopt_, flags.eval);
  prototype_env_ = std::make_shared<learn::WalkingEnv>(make_env());
}

learn::WalkingEnv LearningSetup::make_env() const { return learn::WalkingEnv(model_, anchors_, fixed_, flags_.env); }

PolicyNetwork LearningSetup::to_policy(const learn::Mlp& actor, nlohmann::json training) const {
  PolicyNetwork p;
  p.model = model_->name();
  p.inputs = prototype_env_->input_names();
  p.input_offset = prototype_env_->input_offset();
  p.input_scale = prototype_env_->input_scale();
  p.layers = actor.to_layers();
  p.output_scale = flags_.env.u_max;
  p.u_max = flags_.env.u_max;
  p.training = std::move(training);
  p.validate();
  return p;
}

learn::Evaluator LearningSetup::evaluator() const {
  return [this](const learn::Mlp& actor) {
    auto policy = std::make_shared<const PolicyNetwork>(to_policy(actor, nlohmann::json::object()));
    const PolicyController ctl(policy, model_->section_names());
    const auto report = analysis::evaluate(set_, ctl, model_, iopt_, flags_.eval_threads);
    learn::EvaluationScore s;
    s.success = report.summary.success_rate;
    s.walked = report.summary.walked_rate;
    s.converged = report.summary.converged_rate;
    return s;
  };
}

}  // namespace saunter::cli
