#include "saunter/app/training_spec.hpp"

#include <cmath>

#include "saunter/app/training_task.hpp"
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

namespace {

using T = TrainingSpec;

// The run, the algorithm, the replay and the networks. The hyper-parameters' ranges are the learn
// library's (TrainerOptions::validate, which resolved() runs).
void add_learner_options(OptionSpec<T>& s) {
  const auto tr = [](T& t) -> learn::TrainerOptions& { return t.trainer; };
  s.add("model", &T::model, "walker model (an actuated one)");
  s.add("algo", &T::algo, "ddpg (one OU unit, one update per step) or apex (Ape-X DPG)")
      .one_of({"ddpg", "apex"})
      .refused_as("must be ddpg or apex");
  s.add("actors", &T::actors,
        "noise allocation: apex-2, apex-4 (apex default), apex-6, ddpg (ddpg default: one OU unit), or e.g. "
        "gaussian:2,ou:1,parameter:1 (ddpg: one unit, e.g. gaussian:1)");
  s.add("per", &T::per, "prioritized replay (off: uniform, for ablations)").one_of({"on", "off"}).refused_as("must be on or off");
  s.add("seed", &T::seed, "run seed (every random stream derives from it)");
  s.add("budget", &T::budget, "wall time (10m, 90s, 1.5h) or updates (20000-updates)");
  s.add("lockstep", &T::lockstep, "apex: run the units and the learner in one thread, bit-identical for a seed");
  s.add("stop_at", &T::stop_at, "stop once the evaluation success rate reaches this (0: use the whole budget)");
  s.add("threads", &T::eval_threads, "threads of each evaluation (0: all cores)").also("eval_threads").alias("eval_threads");
  s.add("eval_lanes", &T::eval_lanes,
        "evaluation cases walked together on SIMD lanes (0: auto; 1: one at a time, the scalar reference)");
  s.add_ref("eval_every", [=](T& t) -> long& { return tr(t).eval_every; }, "updates between evaluations (learning-curve rows)");
  s.add_ref("checkpoint_every", [=](T& t) -> long& { return tr(t).checkpoint_every; },
            "updates between checkpoints (0: at the end only)");
  s.add_ref("batch", [=](T& t) -> int& { return tr(t).batch_size; }, "minibatch size").also("batch_size");
  s.add_ref("gamma", [=](T& t) -> double& { return tr(t).gamma; }, "discount");
  s.add_ref("n_step", [=](T& t) -> int& { return tr(t).n_step; }, "n-step returns");
  s.add_ref("warmup", [=](T& t) -> long& { return tr(t).warmup; }, "transitions before the first update");
  s.add_ref("replay_capacity", [=](T& t) -> std::size_t& { return tr(t).replay.capacity; }, "replay capacity (FIFO)");
  s.add_ref("alpha", [=](T& t) -> double& { return tr(t).replay.alpha; }, "priority exponent");
  s.add_ref("beta0", [=](T& t) -> double& { return tr(t).beta0; }, "initial importance exponent (annealed to 1)");
  s.add_ref("beta_updates", [=](T& t) -> long& { return tr(t).beta_anneal_updates; }, "updates over which beta reaches 1")
      .also("beta_anneal_updates");
  s.add("ratio", &T::ratio, "sample-to-insert limit: learner updates per inserted transition (default: 1 ddpg, 0.25 apex)");
  s.add("unit_batch", &T::unit_batch, "apex: steps a unit takes before sending (default 16)");
  s.add("sync_every", &T::sync_every, "apex: unit steps between parameter refreshes (default 64)");
  s.add("unit_lanes", &T::unit_lanes,
        "apex, lock-step and MPI runs: SIMD lanes the units walk on together (default 0: auto; 1: each alone, the "
        "scalar reference)");
  s.add_ref("actor_lr", [=](T& t) -> double& { return tr(t).ddpg.actor_adam.learning_rate; }, "actor learning rate");
  s.add_ref("critic_lr", [=](T& t) -> double& { return tr(t).ddpg.critic_adam.learning_rate; }, "critic learning rate");
  s.add_ref("tau", [=](T& t) -> double& { return tr(t).ddpg.tau; }, "soft target update rate");
  s.add_ref("hard_update", [=](T& t) -> int& { return tr(t).ddpg.hard_update_every; },
            "copy targets every K updates instead (0: soft)")
      .also("hard_update_every");
  s.add_ref("hidden", [=](T& t) -> std::vector<int>& { return tr(t).ddpg.actor_hidden; },
            "hidden layer sizes of both networks")
      .also("actor_hidden")
      .repeatable()
      .at_most_values(8);
  s.add_ref("noise_sigma", [=](T& t) -> double& { return tr(t).units.front().sigma; },
            "Gaussian std / OU diffusion (normalised action units)");
  s.add_ref("param_target", [=](T& t) -> double& { return tr(t).units.front().param_target; },
            "parameter noise: target action distance");
}

// The walking environment, its reward, and the evaluation and validation sets.
void add_task_options(OptionSpec<T>& s) {
  s.add_access<std::string>(
       "task", [](const T& t) { return t.task; }, [](T& t, std::string v) { set_training_task(t, std::move(v)); },
       training_task_help(false))
      .one_of(training_task_names())
      .applied_first();
  s.add_ref("u_max", [](T& t) -> double& { return t.env.u_max; }, "torque bound").in_unit("N m");
  s.add_ref("train_slope_min", [](T& t) -> double& { return t.env.slope_min; }, "training slopes, lower end").in_unit("rad");
  s.add_ref("train_slope_max", [](T& t) -> double& { return t.env.slope_max; }, "training slopes, upper end").in_unit("rad");
  s.add_ref("episode_steps", [](T& t) -> int& { return t.env.max_steps; }, "episode bound");
  s.add_ref("perturbation", [](T& t) -> double& { return t.env.perturbation; }, "relative start perturbation per coordinate");
  s.add_ref("alive_bonus", [](T& t) -> double& { return t.env.reward.alive_bonus; }, "reward per walked step");
  s.add_ref("convergence_weight", [](T& t) -> double& { return t.env.reward.convergence_weight; },
            "weight of the step-to-step change");
  s.add_ref("torque_weight", [](T& t) -> double& { return t.env.reward.torque_weight; }, "weight of (u/u_max)^2");
  s.add_ref("fall_penalty", [](T& t) -> double& { return t.env.reward.fall_penalty; }, "penalty of a fall");
  s.add_ref("eval_slopes", [](T& t) -> int& { return t.eval.slopes; }, "evaluation slopes over the training range");
  s.add_ref("eval_per_slope", [](T& t) -> int& { return t.eval.per_slope; }, "evaluation starts per slope");
  s.add_ref("eval_seed", [](T& t) -> std::uint64_t& { return t.eval.seed; },
            "seed of the evaluation starts (fixed; not the run seed)");
  s.add("validation_seed", &T::validation_seed,
        "seed of the validation starts, on which the best policy is selected (not the evaluation seed)");
  s.add_ref("eval_perturbation", [](T& t) -> double& { return t.eval.perturbation; },
            "relative perturbation of the evaluation starts");
  s.include(terrain_options_spec(), [](T& t) -> TerrainSettings& { return t.terrain; });
}

}  // namespace

const OptionSpec<TrainingSpec>& training_options_spec() {
  static const OptionSpec<TrainingSpec> spec = [] {
    OptionSpec<TrainingSpec> s;
    add_learner_options(s);
    add_task_options(s);
    return s;
  }();
  return spec;
}

namespace {

// The ground of every episode and every evaluation case (a mean left out is each one's own slope).
void set_ground(TrainingSpec& r) {
  const analysis::WalkTerrain ground = r.terrain.walk_terrain();  // OptionError("terrain") if bad
  r.env.terrain = ground.terrain;
  r.env.terrain_seed = ground.seed;
  r.env.preview = ground.preview;
  try {  // a profile that does not wrap must hold an episode and the slope after it
    ground.terrain.check_length(static_cast<long>(r.env.max_steps) + 1);
  } catch (const OptionError& e) {
    throw OptionError("episode_steps", std::to_string(r.env.max_steps), e.reason() + " (an episode draws one slope more)");
  }
  try {
    ground.terrain.check_length(r.eval.steps);
  } catch (const OptionError& e) {
    throw OptionError("terrain", r.terrain.terrain,
                      "the evaluation walks " + std::to_string(r.eval.steps) + " steps: " + e.reason());
  }
}

// The flags a user sets most, checked here so that the message names the flag (the library's own
// checks, run after these, name the option of its struct or none).
void check_flags(const TrainingSpec& r) {
  const learn::TrainerOptions& t = r.trainer;
  require_option(!t.ddpg.actor_hidden.empty(), "hidden", "[]", "needs at least one hidden layer");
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
  require_option(t.batch_size >= 1 && t.batch_size <= 65536, "batch", std::to_string(t.batch_size),
                 "must be in [1, 65536]");
  require_option(t.gamma > 0.0 && t.gamma < 1.0, "gamma", format_g(t.gamma), "must be in (0, 1)");
  require_option(t.replay.capacity >= 1 && t.replay.capacity <= (std::size_t{1} << 40), "replay_capacity",
                 std::to_string(t.replay.capacity), "must be in [1, 2^40]");
  require_option(t.eval_every >= 1, "eval_every", std::to_string(t.eval_every), "must be >= 1 (updates)");
  require_option(r.env.slope_min <= r.env.slope_max, "train_slope_min", format_g(r.env.slope_min),
                 "must be <= {train_slope_max} (" + format_g(r.env.slope_max) + ")");
}

}  // namespace

TrainingSpec TrainingSpec::resolved() const {
  training_options_spec().check(*this);
  TrainingSpec r = *this;
  learn::TrainerOptions& t = r.trainer;
  const learn::NoiseOptions base = t.units.front();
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
  check_flags(r);
  require_option(make_model(r.model)->has_actuator(), "model", r.model,
                 "has no hip actuator to learn a torque for (arc-foot and compass-gait have one)");
  set_ground(r);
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
  nlohmann::json j = {{"model", model},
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
  if (!terrain.flat()) j["terrain"] = terrain_json();  // flat: the record (and identity) of before
  if (task != "easy") j["task"] = task;                // the same
  return j;
}

nlohmann::json TrainingSpec::terrain_json() const { return terrain.walk_terrain().json(); }

}  // namespace saunter::app
