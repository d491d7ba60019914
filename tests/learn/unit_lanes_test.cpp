// Interaction units walked together on SIMD lanes: each unit's transitions and episodes are what
// it gives walking alone (to the lanes' rounding), and the same bits for every grouping of the
// units and every lane count above 1, which is what lets a run split its units over threads and
// processes without changing.
#include <cmath>
#include <iostream>
#include <span>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "saunter/learn/ddpg_learner.hpp"
#include "saunter/learn/trainer.hpp"
#include "saunter/learn/unit_lanes.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "learn/learn_fixtures.hpp"

namespace saunter {
namespace {

using learn::EpisodeRecord;
using learn::InteractionUnit;
using learn::TransitionBatch;
using learn::UnitLanes;

// Several episodes in a test's steps: resets, truncations and falls on lanes.
learn::WalkingEnvOptions env_options() { return test::short_episode_env_options(25); }

// The four units of apex-4 (Gaussian, OU and parameter noise) with one learner's networks; the
// same seeds give the same units.
std::vector<InteractionUnit> make_units() {
  auto make_env = [] { return learn::WalkingEnv(test::arc_foot_model(), test::passive_anchors(), {}, env_options()); };
  const learn::WalkingEnv env = make_env();
  learn::DdpgOptions d;
  d.actor_hidden = d.critic_hidden = {16, 16};
  d.actor_layer_norm = true;
  learn::Rng init(3);
  const learn::DdpgLearner learner(env.observation_dim(), 1, d, init);
  std::vector<InteractionUnit> units;
  const auto noise = learn::unit_allocation("apex-4");
  for (std::size_t i = 0; i < noise.size(); ++i) {
    units.emplace_back(make_env(), noise[i], 0.95, 3, 100 + i);
    units.back().refresh(learner.networks());
  }
  return units;
}

struct Played {
  std::vector<TransitionBatch> batches;  // per unit, every round appended
  std::vector<std::vector<EpisodeRecord>> episodes;
};

constexpr int kRounds = 6, kSteps = 16;

// Plays kRounds rounds of kSteps steps, the units split into `groups` ([first, last) ranges), each
// group on its own UnitLanes of `lanes` lanes.
Played play(int lanes, const std::vector<std::pair<int, int>>& groups) {
  std::vector<InteractionUnit> units = make_units();
  Played p;
  p.batches.resize(units.size());
  p.episodes.resize(units.size());
  for (auto& b : p.batches) b.clear(units.front().env().observation_dim(), 1);
  std::vector<UnitLanes> lanes_of;
  const learn::WalkingEnv& env = units.front().env();
  for (const auto& [first, last] : groups) lanes_of.emplace_back(env.model_ptr(), env.options().integrator, lanes, last - first);
  std::vector<InteractionUnit*> ptrs;
  for (auto& u : units) ptrs.push_back(&u);
  for (int r = 0; r < kRounds; ++r)
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const auto [first, last] = groups[g];
      const auto n = static_cast<std::size_t>(last - first);
      lanes_of[g].collect(std::span<InteractionUnit* const>(ptrs.data() + first, n), kSteps,
                          std::span(p.batches).subspan(static_cast<std::size_t>(first), n),
                          std::span(p.episodes).subspan(static_cast<std::size_t>(first), n));
    }
  return p;
}

bool same_bits(const Played& a, const Played& b) {
  for (std::size_t k = 0; k < a.batches.size(); ++k) {
    const TransitionBatch &x = a.batches[k], &y = b.batches[k];
    if (x.size() != y.size() || x.obs != y.obs || x.action != y.action || x.next_obs != y.next_obs ||
        x.reward != y.reward || x.discount != y.discount)
      return false;
    if (a.episodes[k].size() != b.episodes[k].size()) return false;
    for (std::size_t e = 0; e < a.episodes[k].size(); ++e)
      if (a.episodes[k][e].episode_return != b.episodes[k][e].episode_return ||
          a.episodes[k][e].steps != b.episodes[k][e].steps || a.episodes[k][e].fell != b.episodes[k][e].fell)
        return false;
  }
  return true;
}

TEST(UnitLanes, UnitsWalkedTogetherAgreeWithEachWalkingAlone) {
  if (simd_lane_width() == 0) GTEST_SKIP() << "no SIMD lanes on this processor";
  const Played alone = play(1, {{0, 4}});
  const Played together = play(0, {{0, 4}});
  EXPECT_EQ(UnitLanes(test::arc_foot_model(), env_options().integrator, 0, 4).lanes(), simd_lane_width());
  long transitions = 0, episodes = 0, falls = 0;
  for (std::size_t k = 0; k < alone.batches.size(); ++k) {
    const TransitionBatch &a = alone.batches[k], &t = together.batches[k];
    ASSERT_EQ(a.size(), t.size()) << "unit " << k;
    transitions += a.size();
    // Floats of states that agree to about 1e-10: equal but for the odd last bit, and the
    // actions and rewards computed from them likewise.
    EXPECT_LT((a.obs - t.obs).cwiseAbs().maxCoeff(), 1e-5f) << k;
    EXPECT_LT((a.next_obs - t.next_obs).cwiseAbs().maxCoeff(), 1e-5f) << k;
    EXPECT_LT((a.action - t.action).cwiseAbs().maxCoeff(), 1e-5f) << k;
    EXPECT_LT((a.reward - t.reward).cwiseAbs().maxCoeff(), 1e-5f) << k;
    EXPECT_EQ(a.discount, t.discount) << k;  // where the episodes fell and ended
    ASSERT_EQ(alone.episodes[k].size(), together.episodes[k].size()) << k;
    for (std::size_t e = 0; e < alone.episodes[k].size(); ++e) {
      EXPECT_EQ(alone.episodes[k][e].steps, together.episodes[k][e].steps);
      EXPECT_EQ(alone.episodes[k][e].fell, together.episodes[k][e].fell);
      EXPECT_NEAR(alone.episodes[k][e].episode_return, together.episodes[k][e].episode_return, 1e-6);
      falls += alone.episodes[k][e].fell ? 1 : 0;
    }
    episodes += static_cast<long>(alone.episodes[k].size());
  }
  // n-step transitions: all but the pending window of each unit.
  EXPECT_GE(transitions, 4L * (kRounds * kSteps - 2));
  EXPECT_GE(episodes, 4L * (kRounds * kSteps / 25 - 1));
  std::cout << "[ info ] " << transitions << " transitions, " << episodes << " episodes, " << falls << " falls\n";
}

TEST(UnitLanes, TheSameBitsForEveryGroupingAndLaneCountAboveOne) {
  if (simd_lane_width() == 0) GTEST_SKIP() << "no SIMD lanes on this processor";
  const Played ref = play(0, {{0, 4}});
  EXPECT_TRUE(same_bits(ref, play(0, {{0, 1}, {1, 3}, {3, 4}}))) << "groups of 1, 2 and 1";
  for (int lanes : allowed_lane_counts())
    if (lanes > 1) {
      EXPECT_TRUE(same_bits(ref, play(lanes, {{0, 4}}))) << lanes << " lanes";
    }
  // The scalar path rounds differently: the check above is not comparing a run with itself.
  EXPECT_FALSE(same_bits(ref, play(1, {{0, 4}})));
}

TEST(UnitLanes, RejectsALaneCountTheEnsembleDoesNotAllow) {
  EXPECT_THROW(UnitLanes(test::arc_foot_model(), env_options().integrator, 3, 4), std::invalid_argument);
  EXPECT_EQ(UnitLanes(test::arc_foot_model(), env_options().integrator, 1, 4).lanes(), 1);
}

}  // namespace
}  // namespace saunter
