// Step-map throughput of both integrators (docs/performance.md records the figures).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/simd_target.hpp"
#include "saunter/sim/step_map.hpp"

namespace {

using namespace saunter;

// Repeatedly maps a state on (or converging to) the model's gait, so every step is a real step.
void bench_step(benchmark::State& state, const std::string& model, IntegratorKind kind, StateVector s0,
                double slope) {
  IntegratorOptions o;
  o.kind = kind;
  o.rtol = 1e-10;
  StepMap map(make_model(model), o);
  PassiveController ctl;
  StateVector s = s0;
  long evals = 0, steps = 0;
  for (auto _ : state) {
    const StepResult r = map.step(s, slope, ctl);
    if (!r.walked()) {
      state.SkipWithError("walker fell");
      break;
    }
    s = r.section;
    evals += r.n_evals;
    steps += r.n_steps;
    benchmark::DoNotOptimize(s.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["evals_per_step"] = benchmark::Counter(static_cast<double>(evals) / static_cast<double>(state.iterations()));
  state.counters["rk_steps_per_step"] = benchmark::Counter(static_cast<double>(steps) / static_cast<double>(state.iterations()));
}

StateVector v(std::initializer_list<double> x) {
  StateVector s(static_cast<Eigen::Index>(x.size()));
  Eigen::Index i = 0;
  for (double e : x) s[i++] = e;
  return s;
}

// The seed walker's stable period-1 gait at slope 0.078 (Table 3's slope for state a).
const StateVector kArcGait = v({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});

void BM_ArcFoot_Fast(benchmark::State& st) { bench_step(st, "arc-foot", IntegratorKind::fast, kArcGait, 0.078); }

// One step with its exact Jacobians (the variational equations, 30 states), as Newton, Floquet
// multipliers and the Lyapunov walks of orbit diagrams take it, from the gait at 0.078.
void BM_ArcFoot_Jacobian(benchmark::State& state) {
  IntegratorOptions o;
  o.rtol = 1e-10;
  StepMap map(make_model("arc-foot"), o);
  PassiveController ctl;
  long evals = 0;
  for (auto _ : state) {
    const StepJacobian J = map.step_with_jacobian(kArcGait, 0.078, ctl);
    if (!J.result.walked()) {
      state.SkipWithError("walker fell");
      break;
    }
    evals += J.result.n_evals;
    benchmark::DoNotOptimize(J.dP_ds.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["evals_per_step"] = benchmark::Counter(static_cast<double>(evals) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_ArcFoot_Jacobian);

void BM_ArcFoot_Sundials(benchmark::State& st) {
  bench_step(st, "arc-foot", IntegratorKind::sundials, kArcGait, 0.078);
}
void BM_CompassGait_Fast(benchmark::State& st) {
  bench_step(st, "compass-gait", IntegratorKind::fast, v({0.27102868049905704, -1.0923835898842393, -0.37737394890586157}), 3.0 * M_PI / 180.0);
}
void BM_CompassGait_Sundials(benchmark::State& st) {
  bench_step(st, "compass-gait", IntegratorKind::sundials, v({0.27102868049905704, -1.0923835898842393, -0.37737394890586157}), 3.0 * M_PI / 180.0);
}
void BM_Simplest_Fast(benchmark::State& st) {
  bench_step(st, "simplest", IntegratorKind::fast, v({0.20031090049483, -0.19983247291764}), 0.009);
}

// The direct basin's workload: walkers from the cells of a 20 x 20 slice of the arc-foot section
// at 0.078 (G's narrow slice of docs/performance.md), each walked up to 50 steps or until it falls,
// stepped one at a time on StepMap (lanes 1) or on `lanes` SIMD lanes (the same jobs). Items are
// walking steps (falls included), so items_per_second compares the paths directly.
// Arguments: the SIMD target (SimdTarget as an int; scalar: the scalar step map) and the registers
// per lane group (1, 2 or 4: lanes = that times the target's width).
void BM_ArcFoot_BasinWalks(benchmark::State& state) {
  const auto target = static_cast<SimdTarget>(state.range(0));
  const std::vector<SimdTarget> here = available_simd_targets();
  if (std::find(here.begin(), here.end(), target) == here.end()) {
    state.SkipWithError("this processor cannot run the target");
    return;
  }
  set_simd_target(target);
  const int lanes = target == SimdTarget::scalar ? 1 : static_cast<int>(state.range(1)) * simd_width(target);
  state.SetLabel(std::string(to_string(target)) + ", " + std::to_string(lanes) + " lanes");
  const ModelPtr model = make_model("arc-foot");
  const double slope = 0.078;
  constexpr int kCells = 20, kMaxSteps = 50;
  std::vector<StateVector> starts;
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      const StateVector s = v({0.25 + 0.3 * (i + 0.5) / kCells, -2.2 + 1.2 * (j + 0.5) / kCells, kArcGait[2]});
      if (!model->invalid_start(s, slope)) starts.push_back(s);
    }
  PassiveController ctl;
  StepMap map(model);
  std::unique_ptr<EnsembleStepMap> ens;
  if (lanes > 1) ens = std::make_unique<EnsembleStepMap>(model, IntegratorOptions{}, lanes);
  long steps = 0;
  for (auto _ : state) {
    if (!ens) {
      for (const StateVector& s0 : starts) {
        StateVector s = s0;
        for (int k = 0; k < kMaxSteps; ++k) {
          const StepResult r = map.step(s, slope, ctl);
          ++steps;
          if (!r.walked() || model->invalid_start(r.section, slope)) break;
          s = r.section;
        }
      }
    } else {
      std::size_t next = 0;
      std::vector<int> taken(static_cast<std::size_t>(lanes), 0);
      ens->run(
          [&](int lane) -> std::optional<LaneStart> {
            if (next == starts.size()) return std::nullopt;
            taken[static_cast<std::size_t>(lane)] = 0;
            return LaneStart{starts[next++], slope};
          },
          [&](int lane, const StepResult& r) {
            ++steps;
            return r.walked() && !model->invalid_start(r.section, slope) &&
                   ++taken[static_cast<std::size_t>(lane)] < kMaxSteps;
          });
    }
  }
  state.SetItemsProcessed(steps);
  set_simd_target(std::nullopt);
}

BENCHMARK(BM_ArcFoot_Fast);
BENCHMARK(BM_ArcFoot_BasinWalks)
    ->Args({static_cast<int>(SimdTarget::scalar), 1})
    ->ArgsProduct({{static_cast<int>(SimdTarget::sse2), static_cast<int>(SimdTarget::avx2), static_cast<int>(SimdTarget::avx512)}, {1, 2, 4}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ArcFoot_Sundials);
BENCHMARK(BM_CompassGait_Fast);
BENCHMARK(BM_CompassGait_Sundials);
BENCHMARK(BM_Simplest_Fast);

}  // namespace

BENCHMARK_MAIN();
