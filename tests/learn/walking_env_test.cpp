// The walking MDP: reward formula, falls, truncation, determinism, normalisation, clamping, and
// that a step allocates nothing.
#include <cstdlib>
#include <memory>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/learn/walking_env.hpp"
#include "alloc_counter.hpp"
#include "learn/learn_fixtures.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using learn::StartAnchor;
using learn::StartState;
using learn::WalkingEnv;
using learn::WalkingEnvOptions;
using test::vec;

const ModelPtr& arc_foot() {
  static const ModelPtr m = make_model("arc-foot");
  return m;
}

const std::vector<StartAnchor>& anchors() { return test::passive_anchors(); }

std::vector<StartState> table3() {
  std::vector<StartState> f;
  for (const auto& t : table3_states()) f.push_back({t.name, t.slope, t.section});
  return f;
}

TEST(WalkingEnv, RewardOfOneStepIsTheFormula) {
  WalkingEnvOptions o;
  o.fixed_start_probability = 1.0;  // starts at Table 3 a or b: known states
  o.reward.alive_bonus = 1.5;
  o.reward.convergence_weight = 0.7;
  o.reward.torque_weight = 0.3;
  o.u_max = 2.0;
  WalkingEnv env(arc_foot(), anchors(), table3(), o);
  learn::Rng rng(3);
  Eigen::VectorXf obs(env.observation_dim()), next(env.observation_dim());
  env.reset(rng, obs);
  ASSERT_GE(env.fixed_start_index(), 0);
  const StartState start = table3()[static_cast<std::size_t>(env.fixed_start_index())];
  EXPECT_EQ(env.slope(), start.slope);
  EXPECT_EQ(env.section(), start.state);

  const double u = 0.4;
  const WalkingEnv::Step st = env.step(u, next);
  ASSERT_FALSE(st.fell);
  EXPECT_FALSE(st.truncated);
  EXPECT_EQ(st.u, u);
  // The same step by hand, at the environment's integrator settings.
  StepMap map(arc_foot(), o.integrator);
  ConstantTorqueController ctl(u);
  const StepResult r = map.step(start.state, start.slope, ctl);
  ASSERT_TRUE(r.walked());
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double z = (r.section[i] - start.state[i]) * env.input_scale()[i];
    d2 += z * z;
  }
  const double want = 1.5 - 0.7 * std::sqrt(d2) - 0.3 * (0.4 / 2.0) * (0.4 / 2.0);
  EXPECT_NEAR(st.reward, want, 1e-12);
  EXPECT_NEAR(st.change, std::sqrt(d2), 1e-12);
  EXPECT_GT(d2, 0.01);  // a visible term: Table 3 states are far from the gait
  EXPECT_NEAR(st.duration, r.duration, 1e-12);
  EXPECT_LT((env.section() - r.section).cwiseAbs().maxCoeff(), 1e-12);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(next[i], (r.section[i] - env.input_offset()[i]) * env.input_scale()[i], 1e-5);
}

TEST(WalkingEnv, AFallEndsTheEpisodeWithThePenalty) {
  // Passively, Table 3 state a falls at its fourth step (docs/model.md).
  WalkingEnvOptions o;
  o.fixed_start_probability = 1.0;
  o.reward.fall_penalty = 7.0;
  std::vector<StartState> a{table3()[0]};
  WalkingEnv env(arc_foot(), anchors(), a, o);
  learn::Rng rng(1);
  Eigen::VectorXf obs(4), next(4);
  env.reset(rng, obs);
  WalkingEnv::Step st;
  int k = 0;
  Eigen::VectorXf before(4);
  while (true) {
    before = obs;
    st = env.step(0.0, next);
    ++k;
    if (st.fell || st.truncated) break;
    obs = next;
  }
  EXPECT_EQ(k, 4);
  EXPECT_TRUE(st.fell);
  EXPECT_FALSE(st.truncated);
  EXPECT_EQ(st.reason, FallReason::hip_too_low);
  EXPECT_EQ(st.reward, -7.0);
  EXPECT_EQ(next, before);  // the last valid state's observation
  EXPECT_TRUE(env.done());
  EXPECT_THROW(env.step(0.0, next), std::logic_error);
  env.reset(rng, obs);  // a new episode
  EXPECT_EQ(env.steps(), 0);
  EXPECT_FALSE(env.step(0.0, next).fell);
}

TEST(WalkingEnv, EpisodesAreTruncatedAtMaxSteps) {
  WalkingEnvOptions o;
  o.max_steps = 5;
  o.perturbation = 0.0;
  o.fixed_start_probability = 0.0;
  o.slope_min = o.slope_max = 0.078;
  WalkingEnv env(arc_foot(), anchors(), {}, o);
  learn::Rng rng(2);
  Eigen::VectorXf obs(4), next(4);
  env.reset(rng, obs);
  EXPECT_LT((env.section() - anchors()[0].gait).cwiseAbs().maxCoeff(), 1e-15);
  for (int k = 1; k <= 5; ++k) {
    const auto st = env.step(0.0, next);
    EXPECT_FALSE(st.fell);
    EXPECT_EQ(st.truncated, k == 5) << k;
    // On the gait: the full alive bonus, nothing else (to the integrator's accuracy at rtol 1e-8).
    EXPECT_NEAR(st.reward, o.reward.alive_bonus, 1e-6);
  }
  EXPECT_EQ(env.steps(), 5);
  EXPECT_THROW(env.step(0.0, next), std::logic_error);
}

TEST(WalkingEnv, TheTorqueIsClampedAndItsCostCapped) {
  WalkingEnvOptions o;
  o.perturbation = 0.0;
  o.fixed_start_probability = 0.0;
  o.slope_min = o.slope_max = 0.078;
  o.u_max = 0.1;
  WalkingEnv env(arc_foot(), anchors(), {}, o);
  learn::Rng rng(2);
  Eigen::VectorXf obs(4), n1(4), n2(4);
  env.reset(rng, obs);
  const auto st = env.step(100.0, n1);
  EXPECT_EQ(st.u, 0.1);
  ASSERT_FALSE(st.fell);
  env.reset(rng, obs);
  const auto same = env.step(0.1, n2);
  EXPECT_EQ(n1, n2);
  EXPECT_EQ(st.reward, same.reward);
  EXPECT_NEAR(o.reward.alive_bonus - st.reward - o.reward.convergence_weight * st.change, o.reward.torque_weight, 1e-12);
  env.reset(rng, obs);
  EXPECT_EQ(env.step(-1e9, n1).u, -0.1);
  env.reset(rng, obs);
  EXPECT_THROW(env.step(std::nan(""), n1), std::invalid_argument);
}

TEST(WalkingEnv, ResetsAreDeterministicForASeedAndStayInTheNormalisedBox) {
  WalkingEnvOptions o;
  o.fixed_start_probability = 0.25;
  auto run = [&](std::uint64_t seed) {
    WalkingEnv env(arc_foot(), anchors(), table3(), o);
    learn::Rng rng(seed);
    Eigen::VectorXf obs(4), next(4);
    std::vector<float> trace;
    int fixed = 0;
    for (int e = 0; e < 40; ++e) {
      env.reset(rng, obs);
      fixed += env.fixed_start_index() >= 0;
      EXPECT_GE(env.slope(), o.slope_min - 1e-15);
      EXPECT_LE(env.slope(), o.slope_max + 1e-15);
      for (int i = 0; i < 4; ++i) {
        EXPECT_LE(std::abs(obs[i]), 1.0f + 1e-5f) << i;  // every start lies in the normalisation box
        trace.push_back(obs[i]);
      }
      const auto st = env.step(0.1 * (e % 3), next);
      trace.push_back(static_cast<float>(st.reward));
    }
    EXPECT_GT(fixed, 2);
    EXPECT_LT(fixed, 25);
    return trace;
  };
  const auto a = run(11), b = run(11), c = run(12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(WalkingEnv, NormalisationRoundTripsAndMatchesThePolicyConvention) {
  WalkingEnv env(arc_foot(), anchors(), table3(), {});
  EXPECT_EQ(env.observation_dim(), 4);
  EXPECT_EQ(env.input_names(), (std::vector<std::string>{"theta1", "dtheta1", "dtheta2", "slope"}));
  // Box of the starts: anchors +-20% and the Table 3 states; slopes [0.02, 0.16] and theirs.
  const double p = 0.2;
  double lo = 1e9, hi = -1e9;
  for (const auto& a : anchors()) lo = std::min(lo, a.gait[2] - p * std::abs(a.gait[2])), hi = std::max(hi, a.gait[2] + p * std::abs(a.gait[2]));
  for (const auto& t : table3()) lo = std::min(lo, t.state[2]), hi = std::max(hi, t.state[2]);
  EXPECT_NEAR(env.input_offset()[2], 0.5 * (lo + hi), 1e-14);
  EXPECT_NEAR(env.input_scale()[2], 2.0 / (hi - lo), 1e-12);
  EXPECT_NEAR(env.input_offset()[3], 0.09, 1e-15);
  EXPECT_NEAR(env.input_scale()[3], 1.0 / 0.07, 1e-9);
  const StateVector s = vec({0.41, -1.5, 2.2});
  Eigen::VectorXf obs(4);
  env.normalise(s, 0.13, obs);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(obs[i] / env.input_scale()[i] + env.input_offset()[i], s[i], 1e-6 * (1 + std::abs(s[i])));
  EXPECT_NEAR(obs[3] / env.input_scale()[3] + env.input_offset()[3], 0.13, 1e-7);
}

TEST(WalkingEnv, AStepAllocatesNothing) {
  if (!test::kAllocationsCountable) GTEST_SKIP() << "a sanitizer owns malloc in this build";
  WalkingEnvOptions o;
  o.fixed_start_probability = 0.0;
  WalkingEnv env(arc_foot(), anchors(), table3(), o);
  learn::Rng rng(5);
  Eigen::VectorXf obs(4), next(4);
  env.reset(rng, obs);
  env.step(0.1, next);
  int steps = 0;
  {
    test::AllocationCounter counter;
    for (; steps < 20 && !env.done(); ++steps) env.step(0.05, next);
    EXPECT_EQ(counter.stop(), 0);
  }
  EXPECT_EQ(steps, 20);
  // The counter sees both kinds of allocation.
  test::AllocationCounter sanity;
  auto v = std::make_unique<std::vector<double>>(100);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(100);
  EXPECT_GE(sanity.stop(), 2) << v->size() << e.size();
}

TEST(WalkingEnv, BadOptionsAndInputsAreRejectedByName) {
  auto expect = [](auto make, const std::string& needle) {
    try {
      make();
      ADD_FAILURE() << "accepted; expected " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto with = [&](auto edit, const std::string& needle) {
    WalkingEnvOptions o;
    edit(o);
    expect([&] { WalkingEnv env(arc_foot(), anchors(), {}, o); }, needle);
  };
  with([](WalkingEnvOptions& o) { o.u_max = 0; }, "u_max");
  with([](WalkingEnvOptions& o) { o.max_steps = 0; }, "max_steps");
  with([](WalkingEnvOptions& o) { o.perturbation = 1.0; }, "perturbation");
  with([](WalkingEnvOptions& o) { o.fixed_start_probability = 1.5; }, "fixed_start_probability");
  with([](WalkingEnvOptions& o) { o.slope_min = 0.2; }, "slope_min");
  with([](WalkingEnvOptions& o) { o.reward.fall_penalty = -1; }, "reward.fall_penalty");
  with([](WalkingEnvOptions& o) { o.reward.torque_weight = NAN; }, "reward.torque_weight");
  with([](WalkingEnvOptions& o) { o.integrator.rtol = 0; }, "rtol");
  expect([] { WalkingEnv env(arc_foot(), {}, {}, {}); }, "anchor");
  expect([] { WalkingEnv env(arc_foot(), {{0.1, vec({0.3, -1.0})}}, {}, {}); }, "2 values");
  expect([] { WalkingEnv env(arc_foot(), anchors(), {{"x", 0.1, vec({-0.3, -1.0, 1.0})}}, {}); }, "theta1");
  expect([] { WalkingEnv env(make_model("simplest"), {{0.009, vec({0.2, -0.2})}}, {}, {}); }, "actuator");
  WalkingEnv env(arc_foot(), anchors(), {}, {});
  learn::Rng rng(1);
  Eigen::VectorXf small(3);
  EXPECT_THROW(env.reset(rng, small), std::invalid_argument);
}

// Rough ground: each step on its own slope about the episode's, the observation holding the coming
// step's slope (or, without preview, the mean); the same for a seed, another for another terrain
// seed; a checkpoint of an episode in progress continues it exactly.
TEST(WalkingEnv, OnRoughGroundEachStepHasItsOwnSlopeAndACheckpointContinuesTheEpisode) {
  WalkingEnvOptions o;
  o.fixed_start_probability = 0.0;
  o.max_steps = 12;
  o.terrain = Terrain::parse("normal:sd=0.01");
  auto run = [&](WalkingEnvOptions opt, std::uint64_t seed, std::vector<double>* means = nullptr) {
    WalkingEnv env(arc_foot(), anchors(), {}, opt);
    learn::Rng rng(seed);
    Eigen::VectorXf obs(4), next(4);
    std::vector<double> slopes;
    for (int e = 0; e < 3; ++e) {
      env.reset(rng, obs);
      if (means) means->push_back(env.episode_slope());
      EXPECT_GE(env.episode_slope(), opt.slope_min);
      EXPECT_LE(env.episode_slope(), opt.slope_max);
      while (!env.done()) {
        const double seen = (obs[3] / env.input_scale()[3]) + env.input_offset()[3];
        EXPECT_NEAR(seen, opt.preview ? env.slope() : env.episode_slope(), 1e-6);
        slopes.push_back(env.slope());
        env.step(0.05, next);
        obs = next;
      }
    }
    return slopes;
  };
  std::vector<double> means;
  const auto a = run(o, 5, &means), b = run(o, 5);
  EXPECT_EQ(a, b);
  ASSERT_GT(a.size(), 6u);
  EXPECT_NE(a[0], a[1]);  // rough: the slope changes from step to step
  EXPECT_LT(std::abs(a[0] - means[0]), 0.05);
  WalkingEnvOptions other = o;
  other.terrain_seed = 2;
  EXPECT_NE(run(other, 5), a);
  WalkingEnvOptions blind = o;
  blind.preview = false;
  EXPECT_EQ(run(blind, 5).size(), run(blind, 5).size());  // the observation checks inside run()

  WalkingEnvOptions flat = o;
  flat.terrain = Terrain{};

  // Saved after 4 steps and loaded into a fresh environment: the same rest of the episode.
  WalkingEnv env(arc_foot(), anchors(), {}, o);
  learn::Rng rng(9);
  Eigen::VectorXf obs(4), n1(4), n2(4);
  env.reset(rng, obs);
  for (int k = 0; k < 4 && !env.done(); ++k) env.step(0.05, n1);
  ASSERT_FALSE(env.done());
  std::stringstream ck;
  env.save(ck);
  WalkingEnv copy(arc_foot(), anchors(), {}, o);
  copy.load(ck);
  EXPECT_EQ(copy.slope(), env.slope());
  EXPECT_EQ(copy.episode_slope(), env.episode_slope());
  while (!env.done()) {
    const auto s1 = env.step(0.05, n1), s2 = copy.step(0.05, n2);
    EXPECT_EQ(s1.reward, s2.reward);
    EXPECT_EQ(n1, n2);
    EXPECT_EQ(env.slope(), copy.slope());
  }
  EXPECT_TRUE(copy.done());
  // A flat environment's checkpoint is not a rough one's.
  std::stringstream flat_ck;
  WalkingEnv(arc_foot(), anchors(), {}, flat).save(flat_ck);
  EXPECT_THROW(copy.load(flat_ck), std::invalid_argument);
}

}  // namespace
}  // namespace saunter
