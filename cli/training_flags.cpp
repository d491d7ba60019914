#include "training_flags.hpp"

namespace saunter::cli {
namespace {

// The run, the algorithm, the replay and the networks.
void add_learner_flags(CLI::App& app, app::TrainingSpec& t) {
  app.add_option("--model", t.model, "walker model (an actuated one)")->capture_default_str();
  app.add_option("--algo", t.algo, "ddpg (one OU unit, one update per step) or apex (Ape-X DPG)")
      ->check(CLI::IsMember({"ddpg", "apex"}))
      ->capture_default_str();
  app.add_option("--actors", t.actors,
                 "noise allocation: apex-2, apex-4 (apex default), apex-6, ddpg (ddpg default: one OU unit), "
                 "or e.g. gaussian:2,ou:1,parameter:1 (ddpg: one unit, e.g. gaussian:1)");
  app.add_option("--per", t.per, "prioritized replay (off: uniform, for ablations)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--seed", t.seed, "run seed (every random stream derives from it)")->capture_default_str();
  app.add_option("--budget", t.budget, "wall time (10m, 90s, 1.5h) or updates (20000-updates)")->capture_default_str();
  app.add_flag("--lockstep", t.lockstep, "apex: run the units and the learner in one thread, bit-identical for a seed");
  app.add_option("--stop-at", t.stop_at, "stop once the evaluation success rate reaches this (0: use the whole budget)")
      ->capture_default_str();
  app.add_option("--threads,--eval-threads", t.eval_threads, "threads of each evaluation (0: all cores)")
      ->capture_default_str();
  app.add_option("--eval-lanes", t.eval_lanes,
                 "evaluation cases walked together on SIMD lanes (0: auto; 1: one at a time, the scalar reference)")
      ->capture_default_str();
  app.add_option("--eval-every", t.trainer.eval_every, "updates between evaluations (learning-curve rows)")->capture_default_str();
  app.add_option("--checkpoint-every", t.trainer.checkpoint_every, "updates between checkpoints (0: at the end only)")
      ->capture_default_str();
  app.add_option("--batch", t.trainer.batch_size, "minibatch size")->capture_default_str();
  app.add_option("--gamma", t.trainer.gamma, "discount")->capture_default_str();
  app.add_option("--n-step", t.trainer.n_step, "n-step returns")->capture_default_str();
  app.add_option("--warmup", t.trainer.warmup, "transitions before the first update")->capture_default_str();
  app.add_option("--replay-capacity", t.trainer.replay.capacity, "replay capacity (FIFO)")->capture_default_str();
  app.add_option("--alpha", t.trainer.replay.alpha, "priority exponent")->capture_default_str();
  app.add_option("--beta0", t.trainer.beta0, "initial importance exponent (annealed to 1)")->capture_default_str();
  app.add_option("--beta-updates", t.trainer.beta_anneal_updates, "updates over which beta reaches 1")->capture_default_str();
  app.add_option("--ratio", t.ratio,
                 "sample-to-insert limit: learner updates per inserted transition (default: 1 ddpg, 0.25 apex)");
  app.add_option("--unit-batch", t.unit_batch, "apex: steps a unit takes before sending (default 16)");
  app.add_option("--sync-every", t.sync_every, "apex: unit steps between parameter refreshes (default 64)");
  app.add_option("--unit-lanes", t.unit_lanes,
                 "apex, lock-step and MPI runs: SIMD lanes the units walk on together (default 0: auto; "
                 "1: each alone, the scalar reference)");
  app.add_option("--actor-lr", t.trainer.ddpg.actor_adam.learning_rate, "actor learning rate")->capture_default_str();
  app.add_option("--critic-lr", t.trainer.ddpg.critic_adam.learning_rate, "critic learning rate")->capture_default_str();
  app.add_option("--tau", t.trainer.ddpg.tau, "soft target update rate")->capture_default_str();
  app.add_option("--hard-update", t.trainer.ddpg.hard_update_every, "copy targets every K updates instead (0: soft)")
      ->capture_default_str();
  app.add_option("--hidden", t.trainer.ddpg.actor_hidden, "hidden layer sizes of both networks")->expected(1, 8);
  app.add_option("--noise-sigma", t.trainer.units.front().sigma, "Gaussian std / OU diffusion (normalised action units)")
      ->capture_default_str();
  app.add_option("--param-target", t.trainer.units.front().param_target, "parameter noise: target action distance")
      ->capture_default_str();
}

// The walking environment, its reward, and the evaluation and validation sets.
void add_task_flags(CLI::App& app, app::TrainingSpec& t) {
  app.add_option("--u-max", t.env.u_max, "torque bound [N m]")->capture_default_str();
  app.add_option("--train-slope-min", t.env.slope_min, "training slopes, lower end [rad]")->capture_default_str();
  app.add_option("--train-slope-max", t.env.slope_max, "training slopes, upper end [rad]")->capture_default_str();
  app.add_option("--episode-steps", t.env.max_steps, "episode bound")->capture_default_str();
  app.add_option("--perturbation", t.env.perturbation, "relative start perturbation per coordinate")->capture_default_str();
  app.add_option("--alive-bonus", t.env.reward.alive_bonus, "reward per walked step")->capture_default_str();
  app.add_option("--convergence-weight", t.env.reward.convergence_weight, "weight of the step-to-step change")
      ->capture_default_str();
  app.add_option("--torque-weight", t.env.reward.torque_weight, "weight of (u/u_max)^2")->capture_default_str();
  app.add_option("--fall-penalty", t.env.reward.fall_penalty, "penalty of a fall")->capture_default_str();
  app.add_option("--eval-slopes", t.eval.slopes, "evaluation slopes over the training range")->capture_default_str();
  app.add_option("--eval-per-slope", t.eval.per_slope, "evaluation starts per slope")->capture_default_str();
  app.add_option("--eval-seed", t.eval.seed, "seed of the evaluation starts (fixed; not the run seed)")->capture_default_str();
  app.add_option("--validation-seed", t.validation_seed,
                 "seed of the validation starts, on which the best policy is selected (not the evaluation seed)")
      ->capture_default_str();
  app.add_option("--eval-perturbation", t.eval.perturbation, "relative perturbation of the evaluation starts")
      ->capture_default_str();
}

}  // namespace

void add_training_flags(CLI::App& app, app::TrainingSpec& t) {
  add_learner_flags(app, t);
  add_task_flags(app, t);
}

}  // namespace saunter::cli
