#pragma once
/// A training run as the user describes it (algorithm, noise allocation, budget, hyper-parameters,
/// the walking MDP and the evaluation set), and what it resolves to: the options of learn::Trainer.
/// What `train` and `learning-study` share.
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/terrain_settings.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/learn/walking_env.hpp"

namespace saunter::app {

struct TrainingSpec {
  std::string model = "arc-foot";
  std::string algo = "ddpg";     ///< ddpg | apex
  std::string actors;            ///< noise allocation (apex default apex-4; ddpg: one unit, default ou:1)
  std::string per = "on";        ///< prioritized replay: on | off
  std::uint64_t seed = 1;        ///< run seed (every random stream derives from it)
  std::string budget = "10m";    ///< wall time (10m, 90s, 1.5h) or updates (20000-updates)
  bool lockstep = false;         ///< apex: units and learner in one thread, bit-identical for a seed
  int eval_threads = 0;          ///< threads of each evaluation, in [0, 4096] (0: all cores)
  int eval_lanes = 0;            ///< SIMD lanes of each evaluation (0: auto, 1: the scalar path)
  double stop_at = 0.0;          ///< stop once the evaluation success reaches this (0: whole budget)
  learn::TrainerOptions trainer; ///< hyper-parameters; units.front() is the noise template
  std::optional<double> ratio;   ///< learner updates per inserted transition (default 1 ddpg, 0.25 apex)
  std::optional<int> unit_batch, sync_every;  ///< apex (defaults 16, 64)
  /// apex: SIMD lanes the units of a lock-step round walk on together (default 0: auto; 1: each
  /// alone, the scalar path); the threaded schedule in one process walks each unit in its own thread.
  std::optional<int> unit_lanes;
  /// The named task the walking options started from (training_task.hpp; easy: the defaults). Set
  /// through the option, it resets env, terrain, eval and validation_seed to the task's values.
  std::string task = "easy";
  learn::WalkingEnvOptions env;
  /// The ground of the episodes and of the evaluation and validation sets (--terrain ...; flat by
  /// default). resolved() puts it into env; a mean left out is each episode's (each case's) slope.
  TerrainSettings terrain;
  /// The evaluation set: the best policy and the final one are scored on it after training, and
  /// it is what `saunter evaluate` uses by default.
  analysis::EvaluationSetOptions eval;
  /// The validation set selects the best policy during training: the evaluation set's design with
  /// its own seed, so the score reported on the evaluation set is not the one the policy was
  /// picked on.
  std::uint64_t validation_seed = 2;

  /// The spec with algo, actors, per, budget and seed applied to `trainer`, validated (OptionError
  /// naming the field, or the learn library's std::invalid_argument).
  TrainingSpec resolved() const;
  /// The parameters that define the run (meta.json, the policy file, checkpoint identity); call on
  /// a resolved spec. "terrain" only when the ground is not flat (a flat run's record is as before).
  nlohmann::json describe() const;
  /// The ground of the run as meta.json records it (WalkTerrain::json); call only when not flat.
  nlohmann::json terrain_json() const;
};

/// The training options `train` and `learning-study` share (the second sets algo, actors, seed and
/// stop_at per run), for every front end.
const OptionSpec<TrainingSpec>& training_options_spec();

/// "10m", "90s", "1.5h", "20000-updates" (or "20000updates") into the trainer's budget fields;
/// OptionError on "budget".
void parse_budget(const std::string& s, learn::TrainerOptions& opt);

}  // namespace saunter::app
