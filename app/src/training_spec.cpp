#include "saunter/app/training_spec.hpp"

#include <cmath>

#include "saunter/io/model_file.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::app {

void parse_budget(const std::string& s, learn::TrainerOptions& opt) {
  const std::string why = "expected a wall time such as 10m, 90s, 1.5h, or N-updates such as 20000-updates";
  const OptionError bad("budget", "'" + s + "'", why);
  auto number = [&](const std::string& t) {
    try {
      std::size_t used = 0;
      const double v = std::stod(t, &used);
      if (used != t.size() || !(v > 0.0) || !std::isfinite(v)) throw bad;
      return v;
    } catch (const std::exception&) {
      throw bad;
    }
  };
  for (const std::string suffix : {"-updates", "updates"}) {
    if (s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const double n = number(s.substr(0, s.size() - suffix.size()));
      if (n != std::floor(n) || n > 1e12) throw bad;
      opt.max_updates = static_cast<long>(n);
      opt.max_seconds = 0.0;
      return;
    }
  }
  if (s.empty()) throw bad;
  const char unit = s.back();
  const double scale = unit == 's' ? 1.0 : unit == 'm' ? 60.0 : unit == 'h' ? 3600.0 : 0.0;
  if (scale == 0.0) throw bad;
  opt.max_seconds = number(s.substr(0, s.size() - 1)) * scale;
  opt.max_updates = 0;
}

TrainingSpec TrainingSpec::resolved() const {
  TrainingSpec r = *this;
  learn::TrainerOptions& t = r.trainer;
  const learn::NoiseOptions base = t.units.front();
  require_option(algo == "ddpg" || algo == "apex", "algo", algo, "must be ddpg or apex");
  require_option(per == "on" || per == "off", "per", per, "must be on or off");
  t.ddpg.critic_hidden = t.ddpg.actor_hidden;
  t.replay.prioritized = per == "on";
  t.seed = seed;
  t.stop_at_success = stop_at;
  parse_budget(budget, t);
  if (algo == "ddpg") {
    require_option(!lockstep, "lockstep", "", "is for {algo} apex (ddpg is always single-threaded)");
    // One unit: OU by default (the seed's DDPG), or e.g. gaussian:1 for Gaussian noise.
    t.units = learn::unit_allocation(actors.empty() ? "ddpg" : actors, base);
    if (t.units.size() != 1)
      throw OptionError("actors", "'" + actors + "'", "ddpg has one unit (ou:1, gaussian:1 or parameter:1)");
    t.unit_priorities = false;
    t.threaded = false;
    // One step per update: the seed's DDPG. The ratio still sets the replay ratio.
    if ((unit_batch && *unit_batch != 1) || (sync_every && *sync_every != 1))
      throw OptionError(unit_batch && *unit_batch != 1 ? "unit_batch" : "sync_every", "",
                        "{unit_batch} and {sync_every} are for {algo} apex (ddpg steps once per update)");
    if (unit_lanes && *unit_lanes != 1)
      throw OptionError("unit_lanes", std::to_string(*unit_lanes),
                        "is for {algo} apex (ddpg's one unit walks alone, on the scalar path)");
    t.unit_batch = 1;
    t.sync_every = 1;
    t.unit_lanes = 1;
    t.updates_per_insert = ratio.value_or(1.0);
  } else {
    t.units = learn::unit_allocation(actors.empty() ? "apex-4" : actors, base);
    t.unit_priorities = t.replay.prioritized;
    t.threaded = !lockstep;
    t.updates_per_insert = ratio.value_or(0.25);
    t.unit_batch = unit_batch.value_or(16);
    t.sync_every = sync_every.value_or(64);
    t.unit_lanes = unit_lanes.value_or(0);
  }
  for (const auto& u : t.units) t.ddpg.actor_layer_norm = t.ddpg.actor_layer_norm || u.kind == learn::NoiseKind::parameter;
  require_option(eval_threads >= 0 && eval_threads <= 4096, "eval_threads", std::to_string(eval_threads),
                 "must be in [0, 4096] (0: all cores)");
  try {  // validate_lanes names "lanes"; here the field is eval_lanes
    validate_lanes(eval_lanes);
  } catch (const OptionError& e) {
    throw OptionError("eval_lanes", std::to_string(eval_lanes), e.reason());
  }
  r.eval.slope_min = r.env.slope_min;
  r.eval.slope_max = r.env.slope_max;
  require_option(validation_seed != eval.seed, "validation_seed", std::to_string(validation_seed),
                 "must differ from the evaluation seed {eval_seed} (the validation set must be another set)");
  // The flags a user sets most, checked here so that the message names the flag (the library's
  // own checks below name the option of its struct).
  for (int h : t.ddpg.actor_hidden)
    require_option(h >= 1 && h <= 4096, "hidden", std::to_string(h), "layer sizes must be in [1, 4096]");
  require_option(t.ddpg.actor_hidden.size() <= 16, "hidden", std::to_string(t.ddpg.actor_hidden.size()) + " layers",
                 "at most 16 hidden layers");
  require_option(t.ddpg.actor_adam.learning_rate > 0.0 && t.ddpg.actor_adam.learning_rate < 1.0, "actor_lr",
                 format_g(t.ddpg.actor_adam.learning_rate), "must be in (0, 1)");
  require_option(t.ddpg.critic_adam.learning_rate > 0.0 && t.ddpg.critic_adam.learning_rate < 1.0, "critic_lr",
                 format_g(t.ddpg.critic_adam.learning_rate), "must be in (0, 1)");
  require_option(t.ddpg.tau > 0.0 && t.ddpg.tau <= 1.0, "tau", format_g(t.ddpg.tau), "must be in (0, 1]");
  require_option(r.env.u_max > 0.0 && r.env.u_max <= 1000.0, "u_max", format_g(r.env.u_max), "must be in (0, 1000] N m");
  require_option(make_model(r.model)->has_actuator(), "model", r.model,
                 "has no hip actuator to learn a torque for (arc-foot and compass-gait have one)");
  r.env.validate();
  r.eval.validate();
  t.validate();
  return r;
}

nlohmann::json TrainingSpec::describe() const {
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
          {"unit_lanes", trainer.unit_lanes},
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
           {{"slopes", eval.slopes}, {"per_slope", eval.per_slope}, {"seed", eval.seed}, {"perturbation", eval.perturbation}}},
          {"validation", {{"seed", validation_seed}, {"design", "the evaluation set's, with this seed"}}}};
}

}  // namespace saunter::app
