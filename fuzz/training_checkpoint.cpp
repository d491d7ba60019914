// Training checkpoints (train --resume, learning-study runs): Trainer::resume on the raw bytes, and
// on the same bytes with every checksum recomputed (fuzz_support.hpp), so that mutations reach the
// sections behind them: the trainer's counters, the learner's networks and optimiser, the replay,
// each interaction unit (noise, environment, generator) and the log.
//
// The seed corpus is a checkpoint of a short Ape-X run made by this program with the options below:
//   SAUNTER_FUZZ_WRITE_SEED=fuzz/corpus/training_checkpoint/apex.ckpt ./fuzz_training_checkpoint
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/sim/step_map.hpp"

namespace {

using namespace saunter;

// Small networks and replay: a seed checkpoint of a few tens of kilobytes, quick to mutate.
learn::TrainerOptions options() {
  learn::TrainerOptions o;
  o.ddpg.actor_hidden = {8};
  o.ddpg.critic_hidden = {8};
  o.ddpg.actor_layer_norm = true;
  o.replay.capacity = 256;
  o.units = learn::unit_allocation("apex-4");
  o.unit_priorities = true;
  o.unit_batch = 4;
  o.sync_every = 8;
  o.updates_per_insert = 0.25;
  o.batch_size = 16;
  o.n_step = 3;
  o.warmup = 32;
  o.max_seconds = 0.0;
  o.max_updates = 40;
  o.eval_every = 20;
  o.seed = 3;
  return o;
}

learn::EnvFactory env_factory() {
  static const ModelPtr model = std::make_shared<ArcFootBiped>(ArcFootParameters{});
  static const std::vector<learn::StartAnchor> anchors = [] {
    StepMap map(model);
    PassiveController passive;
    std::vector<learn::StartAnchor> a;
    StateVector guess(3);
    guess << 0.39946, -1.63313, 1.75185;
    for (double slope : {0.078, 0.12}) {
      const auto fp = analysis::find_fixed_point(map, guess, slope, passive);
      if (!fp.converged()) throw std::logic_error("fuzz: the passive gait did not converge");
      a.push_back({slope, fp.state});
    }
    return a;
  }();
  learn::WalkingEnvOptions e;
  e.slope_min = 0.07;
  e.slope_max = 0.125;
  e.max_steps = 20;
  e.fixed_start_probability = 0.0;
  return [e](int) { return learn::WalkingEnv(model, anchors, {}, e); };
}

learn::EvaluationScore no_score(const learn::Mlp&) { return {}; }

void resume_from(const std::string& bytes) {
  learn::Trainer t(options(), env_factory());
  t.set_identity("fuzz");
  std::istringstream is(bytes);
  saunter::fuzz::expect_refusal_or_success([&] { t.resume(is, "fuzz.ckpt"); });
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed = std::getenv("SAUNTER_FUZZ_WRITE_SEED")) {
    learn::Trainer t(options(), env_factory());
    t.set_identity("fuzz");
    t.set_checkpoint(seed);
    t.run(no_score);
    std::cerr << "wrote " << seed << "\n";
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  resume_from(raw);
  const std::string resealed = saunter::fuzz::reseal_checkpoint(raw);
  if (resealed != raw) resume_from(resealed);
  return 0;
}
