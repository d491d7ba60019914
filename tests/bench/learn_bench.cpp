// The learner's hot paths: one DDPG update (the target: batch 256, two hidden layers of 64,
// at most 150 us on one core), a replay sample, one actor decision, and the interaction units'
// steps alone and on SIMD lanes.
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "saunter/learn/ddpg_learner.hpp"
#include "saunter/learn/replay_buffer.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/learn/unit_lanes.hpp"
#include "saunter/model/arc_foot_biped.hpp"

namespace {

using namespace saunter::learn;

ReplayBuffer filled_replay(int n, Rng& rng) {
  ReplayOptions ro;
  ro.capacity = static_cast<std::size_t>(n);
  ReplayBuffer replay(4, 1, ro);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Matrix obs(4, n), next(4, n), act(1, n);
  Eigen::RowVectorXf rew(n), disc(n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < 4; ++i) obs(i, j) = u(rng), next(i, j) = u(rng);
    act(0, j) = u(rng);
    rew[j] = u(rng);
    disc[j] = 0.99f;
  }
  replay.insert(obs, act, rew, next, disc);
  return replay;
}

void BM_DdpgUpdate(benchmark::State& state) {
  Rng rng(1);
  DdpgOptions o;  // 64 x 64 actor and critic
  DdpgLearner learner(4, 1, o, rng);
  ReplayBuffer replay = filled_replay(100000, rng);
  ReplayBatch batch;
  Eigen::RowVectorXd td;
  replay.sample(static_cast<int>(state.range(0)), 0.4, rng, batch);
  for (auto _ : state) {
    learner.update(batch, &td);
    benchmark::DoNotOptimize(td.data());
  }
  state.counters["updates/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DdpgUpdate)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);

void BM_DdpgUpdateWithReplay(benchmark::State& state) {
  Rng rng(1);
  DdpgOptions o;
  DdpgLearner learner(4, 1, o, rng);
  ReplayBuffer replay = filled_replay(100000, rng);
  ReplayBatch batch;
  Eigen::RowVectorXd td;
  for (auto _ : state) {
    replay.sample(256, 0.4, rng, batch);
    learner.update(batch, &td);
    replay.update_priorities(batch.ids, td);
  }
}
BENCHMARK(BM_DdpgUpdateWithReplay)->Unit(benchmark::kMicrosecond);

void BM_ActorDecision(benchmark::State& state) {
  Rng rng(1);
  DdpgLearner learner(4, 1, DdpgOptions{}, rng);
  Matrix obs = Matrix::Random(4, 1);
  MlpWorkspace ws;
  for (auto _ : state) benchmark::DoNotOptimize(learner.actor().forward(obs, ws)(0, 0));
}
BENCHMARK(BM_ActorDecision)->Unit(benchmark::kMicrosecond);

// The four units of the default Ape-X run (apex-4, 64 x 64 networks, the default walking MDP from
// the passive gait at 0.078) playing a round of 16 steps each, as a lock-step round does; the
// argument is --unit-lanes (1: each unit alone on the scalar path). Items: environment steps,
// the actors' decisions, resets and n-step bookkeeping included.
void BM_UnitRound(benchmark::State& state) {
  const auto model = std::make_shared<saunter::ArcFootBiped>(saunter::ArcFootParameters{});
  const std::vector<StartAnchor> anchors{
      {0.078, saunter::StateVector{{0.39946283421933887, -1.6331256938020737, 1.7518529674884624}}}};
  auto env = [&] { return WalkingEnv(model, anchors, {}, WalkingEnvOptions{}); };
  Rng init(1);
  DdpgOptions d;
  d.actor_layer_norm = true;
  const DdpgLearner learner(env().observation_dim(), 1, d, init);
  std::vector<InteractionUnit> units;
  const auto noise = unit_allocation("apex-4");
  for (std::size_t i = 0; i < noise.size(); ++i) {
    units.emplace_back(env(), noise[i], 0.95, 3, 10 + i);
    units.back().refresh(learner.networks());
  }
  std::vector<InteractionUnit*> ptrs;
  for (auto& u : units) ptrs.push_back(&u);
  UnitLanes lanes(model, WalkingEnvOptions{}.integrator, static_cast<int>(state.range(0)), 4);
  std::vector<TransitionBatch> tbs(4);
  std::vector<std::vector<EpisodeRecord>> eps(4);
  for (auto _ : state) {
    for (int k = 0; k < 4; ++k) {
      tbs[k].clear(4, 1);
      eps[k].clear();
    }
    lanes.collect(ptrs, 16, tbs, eps);
    benchmark::DoNotOptimize(tbs.front().reward.data());
  }
  state.SetItemsProcessed(state.iterations() * 64);
  state.counters["lanes"] = lanes.lanes();
}
BENCHMARK(BM_UnitRound)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace
