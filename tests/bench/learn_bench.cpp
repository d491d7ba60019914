// The learner's hot paths: one DDPG update (the target: batch 256, two hidden layers of 64,
// at most 150 us on one core), a replay sample, and one actor decision.
#include <benchmark/benchmark.h>

#include "saunter/learn/ddpg_learner.hpp"
#include "saunter/learn/replay_buffer.hpp"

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

}  // namespace
