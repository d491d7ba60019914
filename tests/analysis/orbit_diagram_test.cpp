// Final-state diagrams: Garcia's simplest walker (period-1 exponent, period-doubling cascade), the
// period and exponent estimators, thread independence, and resuming from a checkpoint.
#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/app/bifurcation_job.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/floquet.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/io/progress_reporter.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

namespace fs = std::filesystem;
using test::vec;
using test::kArcGait;
using test::kGarcia009;
using test::TempDir;


std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The simplest walker followed by continuation from its 0.009 gait up the period-doubling cascade.
OrbitDiagramOptions cascade_options() {
  OrbitDiagramOptions o;
  o.slope_min = 0.009;
  o.slope_max = 0.0195;
  o.slope_count = 22;  // steps of 0.0005
  o.start = kGarcia009;
  o.mode = OrbitStartMode::continue_from_previous;
  o.chunks = 1;
  return o;
}

TEST(OrbitDiagram, PeriodOneExponentIsTheLogOfTheLargestMultiplier) {
  const ModelPtr model = make_model("simplest");
  StepMap map(model);
  PassiveController ctl;
  const StepJacobian J = map.step_with_jacobian(kGarcia009, 0.009, ctl);
  ASSERT_TRUE(J.result.walked());
  const double expected = std::log(floquet(J.dP_ds).spectral_radius);  // log 0.5891...
  EXPECT_NEAR(std::exp(expected), 0.5891, 1e-3);

  OrbitDiagramOptions o;
  o.slope_min = o.slope_max = 0.009;
  o.start = kGarcia009;
  o.transient = 20;
  const SlopeOrbit s = orbit_at_slope(map, ctl, 0, 0.009, kGarcia009, o);
  ASSERT_FALSE(s.fell());
  ASSERT_EQ(s.states.size(), 64u);
  EXPECT_EQ(s.first_step, 21);
  EXPECT_EQ(s.distinct_points, 1);
  ASSERT_TRUE(s.period.has_value());
  EXPECT_EQ(*s.period, 1);
  EXPECT_EQ(regime(s), OrbitRegime::periodic);
  EXPECT_TRUE(s.settled);
  EXPECT_EQ(s.transient_steps(), 20);  // it starts on the gait: settled at once
  EXPECT_LT(s.lyapunov, 0.0);
  EXPECT_NEAR(s.lyapunov, expected, 1e-3);
  EXPECT_TRUE(std::isnan(s.lyapunov_error));  // exact, from the cycle's monodromy matrix
  EXPECT_NEAR(s.mean_step_period, 3.8824637529, 1e-8);
  // Benettin's estimate converges like 1/M; with a rotating, non-normal Jacobian the constant is
  // large, which is why settled cycles use their monodromy matrix.
  EXPECT_NEAR(benettin_exponent(std::vector<StateMatrix>(64, J.dP_ds)), expected, 0.1);

  // The same through the parallel driver.
  const OrbitDiagram d = orbit_diagram(model, {}, ctl, o);
  ASSERT_TRUE(d.complete());
  EXPECT_NEAR(d.slopes[0]->lyapunov, expected, 1e-3);
}

TEST(OrbitDiagram, SimplestWalkerDoublesItsPeriodThenFalls) {
  PassiveController ctl;
  const OrbitDiagram d = orbit_diagram(make_model("simplest"), {}, ctl, cascade_options());
  ASSERT_TRUE(d.complete());
  bool period2 = false;
  for (const auto& s : d.slopes) {
    const double g = s->slope;
    if (g < 0.0149) {  // Garcia et al.: the period-1 gait is stable up to about 0.015
      ASSERT_EQ(regime(*s), OrbitRegime::periodic) << g;
      EXPECT_EQ(*s->period, 1) << g;
      EXPECT_LT(s->lyapunov, 0.0) << g;
    }
    if (g > 0.0150 && g < 0.0176 && s->period == 2) period2 = true;
    if (g > 0.0184) {  // chaos, then falls near 0.019
      const OrbitRegime r = regime(*s);
      EXPECT_TRUE(r == OrbitRegime::chaotic || r == OrbitRegime::fell) << g << " " << to_string(r);
      if (r == OrbitRegime::chaotic) {
        EXPECT_GT(s->lyapunov, 0.0);
      }
    }
  }
  EXPECT_TRUE(period2);
  EXPECT_TRUE(d.slopes.back()->fell());  // 0.0195
  EXPECT_EQ(d.slopes.back()->fall_reason, FallReason::hip_too_low);
  const auto ranges = regime_ranges(d);
  ASSERT_GE(ranges.size(), 3u);
  EXPECT_EQ(ranges.front().regime, OrbitRegime::periodic);
  EXPECT_EQ(ranges.front().slope_from, 0.009);
  EXPECT_EQ(ranges.back().regime, OrbitRegime::fell);
}

TEST(OrbitDiagram, ThreadCountDoesNotChangeResults) {
  TempDir tmp("saunter_orbit_test_");
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  for (OrbitStartMode mode : {OrbitStartMode::fixed_start, OrbitStartMode::continue_from_previous}) {
    OrbitDiagramOptions o = cascade_options();
    o.slope_min = 0.012;
    o.slope_count = 8;
    o.transient = 60;
    o.record = 16;
    o.mode = mode;
    o.chunks = 3;
    std::string csv[3];
    const int threads[3] = {1, 2, 4};
    for (int k = 0; k < 3; ++k) {
      o.threads = threads[k];
      const OrbitDiagram d = orbit_diagram(model, {}, ctl, o);
      ASSERT_TRUE(d.complete());
      const fs::path p = tmp.path() / ("o" + std::to_string(k) + ".csv");
      app::orbit_points_table(*model, d).write_csv(p);
      app::orbit_summary_table(d).write_csv(tmp.path() / "s.csv");
      csv[k] = slurp(p) + slurp(tmp.path() / "s.csv");
    }
    EXPECT_EQ(csv[0], csv[1]) << to_string(mode);
    EXPECT_EQ(csv[0], csv[2]) << to_string(mode);
  }
}

// Fixed starts of the arc-foot walker on ensemble lanes: each slope's orbit is the scalar walk's to
// the lanes' rounding (vectorised sin/cos), whatever the lane count, thread count or grouping.
TEST(OrbitDiagram, SlopesOnEnsembleLanesAgreeWithTheScalarWalk) {
  if (simd_lane_width() == 0) GTEST_SKIP() << "no SIMD lanes on this processor";
  TempDir tmp("saunter_orbit_lanes_");
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  OrbitDiagramOptions o;
  o.slope_min = 0.06;
  o.slope_max = 0.17;  // period 1, period doubling, and falls at the steep end
  o.slope_count = 23;
  o.transient = 60;
  o.transient_max = 300;
  o.record = 16;
  o.lyapunov_steps = 1100;
  o.start = kArcGait;
  o.threads = 2;
  o.lanes = 1;
  const OrbitDiagram ref = orbit_diagram(model, {}, ctl, o);
  ASSERT_TRUE(ref.complete());
  long fell = 0, settled = 0;
  std::string first_csv;
  for (const int lanes : allowed_lane_counts()) {
    if (lanes == 1) continue;
    for (const int threads : {1, 3}) {
      SCOPED_TRACE("lanes " + std::to_string(lanes) + ", threads " + std::to_string(threads));
      o.lanes = lanes;
      o.threads = threads;
      const OrbitDiagram d = orbit_diagram(model, {}, ctl, o);
      ASSERT_TRUE(d.complete());
      fell = settled = 0;
      for (long i = 0; i < o.slope_count; ++i) {
        const SlopeOrbit& a = *ref.slopes[static_cast<std::size_t>(i)];
        const SlopeOrbit& b = *d.slopes[static_cast<std::size_t>(i)];
        EXPECT_EQ(a.settled, b.settled) << i;
        // A chaotic orbit makes a difference of 1e-13 as large as the attractor within a hundred
        // steps: only orbits that settle on a cycle (or fall first) can agree step for step.
        if (!a.settled && !a.fell()) continue;
        EXPECT_EQ(a.fell(), b.fell()) << i;
        EXPECT_EQ(a.fall_step, b.fall_step) << i;
        EXPECT_EQ(a.first_step, b.first_step) << i;
        EXPECT_EQ(a.period, b.period) << i;
        EXPECT_EQ(a.gait, b.gait) << i;
        ASSERT_EQ(a.states.size(), b.states.size()) << i;
        for (std::size_t k = 0; k < a.states.size(); ++k) {
          EXPECT_LT((a.states[k] - b.states[k]).cwiseAbs().maxCoeff(), 1e-10) << i << " step " << k;
          EXPECT_NEAR(a.step_periods[k], b.step_periods[k], 1e-10) << i << " step " << k;
        }
        if (std::isfinite(a.lyapunov) || std::isfinite(b.lyapunov)) {
          EXPECT_NEAR(a.lyapunov, b.lyapunov, 1e-6) << i;
        }
        fell += a.fell() ? 1 : 0;
        settled += a.settled ? 1 : 0;
      }
      // Any lane count > 1 and any thread count: the same bits.
      const fs::path p = tmp.path() / "o.csv";
      app::orbit_points_table(*model, d).write_csv(p);
      app::orbit_summary_table(d).write_csv(tmp.path() / "s.csv");
      const std::string csv = slurp(p) + slurp(tmp.path() / "s.csv");
      if (first_csv.empty()) first_csv = csv;
      EXPECT_EQ(csv, first_csv);
    }
  }
  EXPECT_GT(settled, 10);  // most slopes settle on a cycle ...
  EXPECT_GT(fell, 0);      // ... and the steep end falls
}

// Under the shipped policy (a torque per step, one controller per slope): the lanes give the scalar
// orbits, and the policy keeps period 1 beyond the passive period doubling.
TEST(OrbitDiagram, PolicySlopesOnEnsembleLanesAgreeWithTheScalarWalk) {
  if (simd_lane_width() == 0) GTEST_SKIP() << "no SIMD lanes on this processor";
  const ModelPtr model = make_model("arc-foot");
  const auto ctl = make_closed_loop("policy:" + (test::source_dir() / "data/policies/arc-foot-ddpg-per.json").string(),
                                    model, {}, std::nullopt);
  OrbitDiagramOptions o;
  o.slope_min = 0.05;
  o.slope_max = 0.15;
  o.slope_count = 9;
  o.transient = 60;
  o.transient_max = 200;
  o.record = 8;
  o.lyapunov = false;
  o.start = kArcGait;
  o.threads = 2;
  o.lanes = 1;
  const OrbitDiagram ref = orbit_diagram(model, {}, *ctl, o);
  o.lanes = 0;
  const OrbitDiagram d = orbit_diagram(model, {}, *ctl, o);
  ASSERT_TRUE(ref.complete() && d.complete());
  int settled = 0;
  for (long i = 0; i < o.slope_count; ++i) {
    const SlopeOrbit& a = *ref.slopes[static_cast<std::size_t>(i)];
    const SlopeOrbit& b = *d.slopes[static_cast<std::size_t>(i)];
    ASSERT_EQ(a.settled, b.settled) << i;
    EXPECT_EQ(a.fell(), b.fell()) << i;
    if (!a.settled) continue;
    ++settled;
    EXPECT_EQ(a.period, b.period) << i;
    ASSERT_EQ(a.states.size(), b.states.size()) << i;
    for (std::size_t k = 0; k < a.states.size(); ++k)
      EXPECT_LT((a.states[k] - b.states[k]).cwiseAbs().maxCoeff(), 1e-10) << i << " step " << k;
  }
  EXPECT_GE(settled, 5);
}

TEST(OrbitDiagram, ResumeAfterAnInterruptionGivesTheUninterruptedFiles) {
  TempDir tmp("saunter_orbit_test_");
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  const IntegratorOptions iopt;
  for (OrbitStartMode mode : {OrbitStartMode::fixed_start, OrbitStartMode::continue_from_previous}) {
    OrbitDiagramOptions o = cascade_options();
    o.slope_min = 0.0145;  // fixed start: some slopes fall; continued: chaos near the end
    o.slope_count = 12;
    o.transient = 60;
    o.record = 16;
    o.mode = mode;
    o.chunks = 2;
    o.threads = 2;
    o.gait_guess = kGarcia009;  // the gait columns round-trip too
    o.gait_slope = 0.009;
    const nlohmann::json params = orbit_diagram_parameters(*model, ctl, iopt, o);
    const fs::path full = tmp.path() / "full.csv", out = tmp.path() / "orbit.csv";
    const OrbitDiagram ref = orbit_diagram(model, iopt, ctl, o);
    app::orbit_points_table(*model, ref).write_csv(full);
    app::orbit_summary_table(ref).write_csv(tmp.path() / "full_summary.csv");

    // First run: stopped after 5 slopes (the test hook stands in for Ctrl-C).
    std::atomic<bool> stop{false};
    {
      OrbitCheckpoint cp(out, *model, {{"parameters", params}});
      int n = 0;
      OrbitDiagramHooks hooks;
      hooks.stop = &stop;
      hooks.on_slope_done = [&](const SlopeOrbit& s) {
        cp.append(s);
        if (++n == 5) stop = true;
      };
      const OrbitDiagram part = orbit_diagram(model, iopt, ctl, o, {}, hooks);
      EXPECT_FALSE(part.complete());
      EXPECT_GE(part.finished(), 5);
      EXPECT_LT(part.finished(), 12);
    }
    // A torn row, as a kill during a write leaves it, is ignored.
    std::ofstream(OrbitCheckpoint::orbit_path(out), std::ios::app) << "0.0195,3,0.1";
    std::ofstream(OrbitCheckpoint::summary_path(out), std::ios::app) << "0.0195,walked,,";

    // Second run: resumes, recomputes only the missing slopes.
    std::vector<SlopeOrbit> finished = OrbitCheckpoint::load(out, *model, o, params);
    EXPECT_GE(finished.size(), 5u);
    const std::size_t resumed = finished.size();
    long computed = 0;
    OrbitDiagram d;
    {
      OrbitCheckpoint cp(out, *model, {{"parameters", params}}, finished);
      OrbitDiagramHooks hooks;
      hooks.on_slope_done = [&](const SlopeOrbit& s) {
        cp.append(s);
        ++computed;
      };
      d = orbit_diagram(model, iopt, ctl, o, std::move(finished), hooks);
    }
    ASSERT_TRUE(d.complete());
    EXPECT_EQ(computed, 12 - static_cast<long>(resumed));
    app::orbit_points_table(*model, d).write_csv(out);
    app::orbit_summary_table(d).write_csv(tmp.path() / "summary.csv");
    EXPECT_EQ(slurp(out), slurp(full)) << to_string(mode);
    EXPECT_EQ(slurp(tmp.path() / "summary.csv"), slurp(tmp.path() / "full_summary.csv")) << to_string(mode);
    // The checkpoint now holds every slope, and reloads to the same results.
    EXPECT_EQ(OrbitCheckpoint::load(out, *model, o, params).size(), 12u);
    OrbitCheckpoint::remove(out);
    EXPECT_FALSE(OrbitCheckpoint::exists(out));
  }
}

TEST(OrbitDiagram, CheckpointOfOtherParametersIsRejected) {
  TempDir tmp("saunter_orbit_test_");
  const ModelPtr model = make_model("simplest");
  PassiveController ctl;
  OrbitDiagramOptions o = cascade_options();
  const fs::path out = tmp.path() / "o.csv";
  EXPECT_THROW(OrbitCheckpoint::load(out, *model, o, orbit_diagram_parameters(*model, ctl, {}, o)),
               std::invalid_argument);  // none there
  { OrbitCheckpoint cp(out, *model, {{"parameters", orbit_diagram_parameters(*model, ctl, {}, o)}}); }
  EXPECT_TRUE(OrbitCheckpoint::exists(out));
  EXPECT_TRUE(OrbitCheckpoint::load(out, *model, o, orbit_diagram_parameters(*model, ctl, {}, o)).empty());
  o.slope_max = 0.02;
  try {
    OrbitCheckpoint::load(out, *model, o, orbit_diagram_parameters(*model, ctl, {}, o));
    FAIL() << "accepted a checkpoint of other parameters";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("slope_max: 0.0195 there, 0.02 here"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(OrbitDiagram, OptionsNameTheBadField) {
  auto message = [](const OrbitDiagramOptions& o) -> std::string {
    try {
      o.validate(*make_model("simplest"));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  OrbitDiagramOptions good = cascade_options();
  EXPECT_EQ(message(good), "");
  auto bad = [&](auto edit) {
    OrbitDiagramOptions o = good;
    edit(o);
    return message(o);
  };
  EXPECT_EQ(bad([](auto& o) { o.slope_max = 0.001; }).rfind("slope_max", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.slope_min = NAN; }).rfind("slope_min", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.slope_count = 0; }).rfind("slope_count", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.slope_max = o.slope_min; }).rfind("slope_count", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.record = 0; }).rfind("record", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.transient = -1; }).rfind("transient", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.transient_max = -1; }).rfind("transient_max", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.lyapunov_steps = 100; }).rfind("lyapunov_steps", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.chunks = 0; }).rfind("chunks", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.gait_guess = vec({0.2}); }).rfind("gait_guess", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.threads = -1; }).rfind("threads", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.cluster_tol = 0; }).rfind("cluster_tol", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.start = vec({0.2, -0.2, 1.0}); }).rfind("start", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.start = vec({-0.2, -0.2}); }).rfind("start", 0), 0u);
  EXPECT_EQ(bad([](auto& o) { o.start = StateVector(); }).rfind("start", 0), 0u);
}

TEST(OrbitDiagram, PeriodAndExponentEstimators) {
  std::vector<StateVector> two;
  for (int k = 0; k < 16; ++k) two.push_back(vec({k % 2 ? 0.3 : 0.1, 1.0 + 1e-8 * k}));  // drifting slowly
  EXPECT_EQ(orbit_period(two, 1e-6), 2);
  std::vector<StateVector> walk;  // never repeats
  for (int k = 0; k < 16; ++k) walk.push_back(vec({std::sin(1.0 + k * k), 0.0}));
  EXPECT_FALSE(orbit_period(walk, 1e-6).has_value());
  EXPECT_EQ(count_distinct_points(walk, 1e-6), 16);
  std::vector<StateVector> converging;  // few distinct points, but not a cycle
  for (int k = 0; k < 16; ++k) converging.push_back(vec({k < 2 ? 0.1 * k : 0.5, 0.0}));
  EXPECT_EQ(count_distinct_points(converging, 1e-6), 3);
  EXPECT_FALSE(orbit_period(converging, 1e-6).has_value());

  StateMatrix A(2, 2);
  A << 0.5, 0.0, 0.0, -0.25;
  EXPECT_NEAR(benettin_exponent(std::vector<StateMatrix>(200, A)), std::log(0.5), 1e-2);
  StateMatrix B(2, 2);  // a period-2 product with spectral radius 0.5 * 3 = 1.5 per two steps
  B << 0.0, 3.0, 0.5, 0.0;
  EXPECT_NEAR(periodic_orbit_exponent({B, B, B, B}, 2), std::log(1.5) / 2, 1e-12);
}

// Issue 12: the arc-foot walker from its 0.078 gait at 0.13697, where the gait's multipliers have
// modulus 0.94: after 200 steps the record repeated every 2 steps within 1e-6 but not every step,
// and the code as found called it period 2. Newton says which cycle the walk approaches and how
// far it still is: it settles on the period-1 gait after a few more steps.
TEST(OrbitDiagram, ASlowlyConvergingOrbitIsNotTakenForAPeriodTwoCycle) {
  const ModelPtr model = make_model("arc-foot");
  StepMap map(model);
  PassiveController ctl;
  const double slope = 0.13696969696969699;  // grid slope 67 of 100 over [0.005, 0.2]
  OrbitDiagramOptions o;
  o.slope_min = o.slope_max = slope;
  o.start = kArcGait;
  SlopeOrbit s = orbit_at_slope(map, ctl, 0, slope, kArcGait, o);
  ASSERT_FALSE(s.fell());
  EXPECT_TRUE(s.settled);
  EXPECT_GT(s.transient_steps(), 200);
  ASSERT_TRUE(s.period.has_value());
  EXPECT_EQ(*s.period, 1);
  EXPECT_NEAR(s.lyapunov, std::log(0.9418369415), 1e-6);  // the gait's spectral radius
  EXPECT_EQ(regime(s), OrbitRegime::periodic);

  // With the transient fixed at 200 steps the walk has not settled, and says so.
  o.transient_max = 0;
  s = orbit_at_slope(map, ctl, 0, slope, kArcGait, o);
  EXPECT_FALSE(s.settled);
  EXPECT_EQ(s.transient_steps(), 200);
  EXPECT_FALSE(s.period.has_value());
  EXPECT_EQ(regime(s), OrbitRegime::unsettled);
  EXPECT_LT(s.lyapunov, 0.0);  // the block estimate: converging
}

TEST(OrbitDiagram, LyapunovBlocksGiveTheExponentWithItsUncertainty) {
  // A constant contraction: the exact exponent, no spread.
  StateMatrix A(2, 2);
  A << 0.5, 0.0, 0.0, -0.25;
  LyapunovBlocks c;
  for (int k = 0; k < 1100; ++k) c.add(A);
  EXPECT_EQ(c.blocks(), 10);  // the warm-up block is not counted
  EXPECT_NEAR(c.mean(), std::log(0.5), 1e-12);
  EXPECT_LT(c.error(), 1e-12);
  EXPECT_TRUE(c.decided());

  // Growth exp(0.05 + U(-0.5, 0.5)) per step: block means of 100 steps spread by 0.5/sqrt(3)/10.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  LyapunovBlocks b;
  StateMatrix J(1, 1);
  for (int k = 0; k < 5000; ++k) {
    J(0, 0) = std::exp(0.05 + u(rng));
    b.add(J);
  }
  EXPECT_EQ(b.blocks(), 49);
  const double expected_error = 0.5 / std::sqrt(3.0) / 10.0 / std::sqrt(49.0);
  EXPECT_GT(b.error(), 0.6 * expected_error);
  EXPECT_LT(b.error(), 1.5 * expected_error);
  EXPECT_NEAR(b.mean(), 0.05, 4 * b.error());
  EXPECT_TRUE(b.decided());

  // Positive, but not beyond its uncertainty: not chaos.
  SlopeOrbit o;
  o.first_step = 201;
  o.states.assign(64, vec({0.0, 0.0}));
  o.distinct_points = 64;
  o.lyapunov = 0.013;
  o.lyapunov_error = 0.01;
  o.lyapunov_steps = 1100;
  EXPECT_EQ(regime(o), OrbitRegime::unsettled);
  o.lyapunov_error = 0.002;
  EXPECT_EQ(regime(o), OrbitRegime::chaotic);
  o.lyapunov_steps = 64;  // too short an estimate to decide anything
  EXPECT_EQ(regime(o), OrbitRegime::unsettled);
  // Many standard errors above zero, but 0.025 e-folds over 1000 steps: a slow drift, not chaos.
  o.lyapunov_steps = 1100;
  o.lyapunov = 2.5e-5;
  o.lyapunov_error = 3.5e-6;
  EXPECT_EQ(regime(o), OrbitRegime::unsettled);
}

// The arc-foot walker 1e-5 past its period doubling, started just off its (barely) unstable gait:
// the walk drifts away from it for thousands of steps at a rate of about 1e-4 per step, which a
// block estimate measures as a small positive exponent many standard errors from zero.
TEST(OrbitDiagram, ASlowDepartureFromAnUnstableGaitIsNotChaos) {
  const ModelPtr model = make_model("arc-foot");
  StepMap map(model);
  PassiveController ctl;
  OrbitDiagramOptions o;
  o.slope_min = o.slope_max = 0.13988721804511278;  // grid slope 276 of 400 over [0.005, 0.2]
  o.start = kArcGait;
  o.gait_guess = kArcGait;
  o.gait_slope = 0.078;
  o.transient_max = 2000;
  o.lyapunov_steps = 2000;
  const std::vector<SlopeGait> g = period_one_gaits(map, ctl, o);
  ASSERT_EQ(g[0].status, GaitStatus::unstable);
  EXPECT_LT(g[0].spectral_radius, 1.001);
  const SlopeOrbit s = orbit_at_slope(map, ctl, 0, o.slope_min, gait_start(g, 0, *model, o), o);
  ASSERT_FALSE(s.fell());
  EXPECT_FALSE(s.settled);
  EXPECT_LT(std::abs(s.lyapunov), 1e-3);
  EXPECT_EQ(regime(s), OrbitRegime::unsettled) << s.lyapunov << " +- " << s.lyapunov_error;
}

TEST(OrbitDiagram, PeriodOneGaitIsContinuedOverTheGrid) {
  const ModelPtr model = make_model("simplest");
  StepMap map(model);
  PassiveController ctl;
  OrbitDiagramOptions o = cascade_options();
  o.slope_min = 0.012;  // the continuation starts at 0.009, below the grid
  o.slope_count = 16;
  o.gait_guess = kGarcia009;
  o.gait_slope = 0.009;
  const std::vector<SlopeGait> g = period_one_gaits(map, ctl, o);
  ASSERT_EQ(g.size(), 16u);
  for (long i = 0; i < 16; ++i) {
    const SlopeGait& e = g[static_cast<std::size_t>(i)];
    const double slope = o.slope(i);
    ASSERT_TRUE(e.found()) << slope;  // the branch goes on, unstable, past the doubling at 0.0150884
    EXPECT_EQ(e.status, slope < 0.0150884 ? GaitStatus::stable : GaitStatus::unstable) << slope;
    const StepResult r = map.step(e.state, slope, ctl);
    ASSERT_TRUE(r.walked());
    EXPECT_LT((r.section - e.state).cwiseAbs().maxCoeff(), 1e-10) << slope;
  }
  // Where the gait is unstable the start is nudged off it, so that the walk leaves it.
  const StateVector s = gait_start(g, 15, *model, o);
  EXPECT_GT((s - g[15].state).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_EQ(gait_start(g, 0, *model, o), g[0].state);
  // Without a guess nothing is looked up, and the diagram's falls cannot be told apart.
  o.gait_guess = StateVector();
  for (const SlopeGait& e : period_one_gaits(map, ctl, o)) EXPECT_EQ(e.status, GaitStatus::not_looked_up);
}

TEST(ProgressReporter, DrawsOneUpdatingLineWithAnEta) {
  std::ostringstream out;
  {
    ProgressReporter p(10, "slopes", 2, out, true);
    p.advance(3);
    EXPECT_EQ(p.done(), 5);
    EXPECT_EQ(p.line().rfind("slopes 5/10 (50.0%), elapsed 0:00, ETA ", 0), 0u) << p.line();
  }
  const std::string s = out.str();
  EXPECT_EQ(s.front(), '\r');
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1);  // the final line
  EXPECT_NE(s.find("slopes 5/10"), std::string::npos);
  std::ostringstream quiet;
  { ProgressReporter p(10, "cells", 0, quiet, false); p.advance(10); }
  EXPECT_TRUE(quiet.str().empty());
  EXPECT_EQ(format_duration(3725), "1:02:05");
  EXPECT_EQ(format_duration(65), "1:05");
}

}  // namespace
}  // namespace saunter::analysis
