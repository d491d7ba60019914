// The passive gait table and the evaluation set: determinism, contents, agreement with walk(),
// independence of the thread count.
#include <cmath>
#include <memory>
#include <optional>

#include <gtest/gtest.h>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/gait_table.hpp"
#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/sim/walk.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

const ModelPtr& arc_foot() {
  static const ModelPtr m = make_model("arc-foot");
  return m;
}

TEST(GaitTable, ContinuesThePassiveGaitAlongTheGrid) {
  const std::vector<double> slopes = slope_grid(0.02, 0.16, 29);
  GaitTableOptions o;
  o.start_slope = 0.078;
  const auto table = passive_gait_table(arc_foot(), slopes, IntegratorOptions{}, o);
  ASSERT_EQ(table.size(), slopes.size());
  StepMap map(arc_foot());
  PassiveController passive;
  for (const auto& e : table) {
    ASSERT_TRUE(e.found) << e.slope;
    EXPECT_EQ(e.source_slope, e.slope);
    // A fixed point of the passive step map at its slope.
    const StepResult r = map.step(e.gait, e.slope, passive);
    ASSERT_TRUE(r.walked());
    EXPECT_LT((r.section - e.gait).cwiseAbs().maxCoeff(), 1e-9) << e.slope;
    // Stable below the period doubling at 0.13988, unstable above.
    if (e.slope < 0.139) {
      EXPECT_LT(e.spectral_radius, 1.0) << e.slope;
    }
    if (e.slope > 0.141) {
      EXPECT_GT(e.spectral_radius, 1.0) << e.slope;
    }
  }
  // The published gait at 0.078 lies on the branch: continue to it exactly (Newton from a rough
  // guess instead of the search, too).
  o.start_slope = 0.1;
  o.start_guess = test::vec({0.44, -1.69, 2.57});
  const auto at = passive_gait_table(arc_foot(), {0.078}, IntegratorOptions{}, o);
  ASSERT_TRUE(at[0].found);
  EXPECT_LT((at[0].gait - test::vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624})).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(GaitTable, SlopesWithoutAGaitTakeTheNearestOne) {
  GaitTableOptions o;
  o.start_slope = 0.078;
  o.start_guess = test::vec({0.4, -1.63, 1.75});
  // No walking on a 0.6 rad slope; 0.3 is further from 0.078 than 0.1 is.
  const auto table = passive_gait_table(arc_foot(), {0.6, 0.078, 0.1}, IntegratorOptions{}, o);
  ASSERT_TRUE(table[1].found);
  ASSERT_TRUE(table[2].found);
  EXPECT_FALSE(table[0].found);
  EXPECT_EQ(table[0].source_slope, 0.1);
  EXPECT_EQ(table[0].gait, table[2].gait);
  EXPECT_THROW(passive_gait_table(arc_foot(), {}, IntegratorOptions{}, o), std::invalid_argument);
}

EvaluationSetOptions small_set() {
  EvaluationSetOptions o;
  o.slope_min = 0.05;
  o.slope_max = 0.15;
  o.slopes = 3;
  o.per_slope = 3;
  o.steps = 40;
  o.window = 5;
  return o;
}

TEST(EvaluationSet, IsFixedByTheSeedAndHoldsTheTable3States) {
  const IntegratorOptions iopt;
  const EvaluationSet a = build_evaluation_set(arc_foot(), iopt, small_set());
  const EvaluationSet b = build_evaluation_set(arc_foot(), iopt, small_set());
  EvaluationSetOptions other = small_set();
  other.seed = 2;
  const EvaluationSet c = build_evaluation_set(arc_foot(), iopt, other);
  ASSERT_EQ(a.cases.size(), 2u + 3u * 3u);
  ASSERT_EQ(c.cases.size(), a.cases.size());
  int differ = 0;
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    EXPECT_EQ(a.cases[i].start, b.cases[i].start);
    EXPECT_EQ(a.cases[i].label, b.cases[i].label);
    differ += a.cases[i].start != c.cases[i].start;
  }
  EXPECT_EQ(differ, 9);  // every perturbed start moves with the seed, Table 3 does not
  // Table 3 first, at their own slopes.
  for (int k = 0; k < 2; ++k) {
    const auto& t = table3_states()[static_cast<std::size_t>(k)];
    EXPECT_TRUE(a.cases[static_cast<std::size_t>(k)].table3);
    EXPECT_EQ(a.cases[static_cast<std::size_t>(k)].label, t.name);
    EXPECT_EQ(a.cases[static_cast<std::size_t>(k)].slope, t.slope);
    EXPECT_EQ(a.cases[static_cast<std::size_t>(k)].start, t.section);
  }
  // The others: within +-20% of each coordinate of the passive gait of their slope.
  for (std::size_t i = 2; i < a.cases.size(); ++i) {
    const auto& cs = a.cases[i];
    ASSERT_GE(cs.slope_index, 0);
    EXPECT_EQ(cs.slope, a.slopes[static_cast<std::size_t>(cs.slope_index)]);
    const StateVector& g = a.gaits[static_cast<std::size_t>(cs.slope_index)].gait;
    for (int j = 0; j < 3; ++j) EXPECT_LE(std::abs(cs.start[j] / g[j] - 1.0), 0.2 + 1e-12);
  }
  EvaluationSetOptions none = small_set();
  none.include_table3 = false;
  EXPECT_EQ(build_evaluation_set(arc_foot(), iopt, none).cases.size(), 9u);
}

TEST(EvaluationSet, PassiveResultsAgreeWithADirectWalkAndNotWithTheThreads) {
  IntegratorOptions iopt;
  iopt.rtol = 1e-8;
  const EvaluationSet set = build_evaluation_set(arc_foot(), iopt, small_set());
  PassiveController passive;
  // The scalar path, bit for bit walk() (the lanes agree with it to rounding: the test below).
  const EvaluationReport one = evaluate(set, passive, arc_foot(), iopt, 1, {}, 1);
  const EvaluationReport three = evaluate(set, passive, arc_foot(), iopt, 3, {}, 1);
  ASSERT_EQ(one.results.size(), set.cases.size());
  StepMap map(arc_foot(), iopt);
  int successes = 0, walked = 0;
  for (std::size_t i = 0; i < set.cases.size(); ++i) {
    const EvaluationCase& c = set.cases[i];
    const CaseResult& r = one.results[i];
    const CaseResult& q = three.results[i];
    EXPECT_EQ(r.steps_walked, q.steps_walked);
    EXPECT_EQ(r.converged, q.converged);
    EXPECT_EQ(r.final_state, q.final_state);
    EXPECT_TRUE(std::isnan(r.window_change) ? std::isnan(q.window_change) : r.window_change == q.window_change);
    EXPECT_TRUE(std::isnan(r.final_change) ? std::isnan(q.final_change) : r.final_change == q.final_change);
    WalkOptions w;
    w.steps = 40;
    const WalkResult wr = walk(map, c.start, c.slope, passive, w);
    EXPECT_EQ(r.steps_walked, wr.steps_walked()) << c.label;
    EXPECT_EQ(r.fell, wr.fell()) << c.label;
    if (wr.fell()) {
      EXPECT_EQ(r.fall_reason, wr.steps.back().result.reason);
    }
    // Converged: the last 5 changes below 1e-3.
    bool conv = !wr.fell();
    for (std::size_t k = wr.steps.size() - 5; conv && k < wr.steps.size(); ++k) {
      const StateVector& prev = k == 0 ? c.start : wr.steps[k - 1].result.section;
      conv = (wr.steps[k].result.section - prev).cwiseAbs().maxCoeff() < 1e-3;
    }
    EXPECT_EQ(r.converged, conv) << c.label;
    EXPECT_EQ(r.mean_abs_u, 0.0);
    if (!wr.fell()) {
      EXPECT_EQ(r.final_state, wr.steps.back().result.section);
    }
    successes += r.success();
    walked += !r.fell;
  }
  // Table 3 a falls passively at its fourth step (docs/model.md).
  EXPECT_TRUE(one.results[0].fell);
  EXPECT_EQ(one.results[0].steps_walked, 3);
  ASSERT_EQ(one.summary.table3.size(), 2u);
  EXPECT_EQ(one.summary.table3[0].outcome, "hip_too_low");
  EXPECT_EQ(one.summary.successes, successes);
  EXPECT_EQ(one.summary.walked, walked);
  EXPECT_NEAR(one.summary.success_rate, successes / 11.0, 1e-15);
  ASSERT_EQ(one.summary.per_slope.size(), 3u);
  int per = 0;
  for (const auto& p : one.summary.per_slope) {
    per += p.successes;
    EXPECT_EQ(p.cases, 3);
  }
  EXPECT_EQ(per + (one.results[0].success() ? 1 : 0) + (one.results[1].success() ? 1 : 0), successes);
  // The passive walker does settle at 0.05 (radius well below 1) from most of these starts.
  EXPECT_GE(one.summary.per_slope[0].successes, 1);
}

TEST(EvaluationSet, TheThreadCountDoesNotChangeTheResultsBitForBit) {
  const EvaluationSet set = build_evaluation_set(arc_foot(), IntegratorOptions{}, small_set());
  ConstantTorqueController ctl(0.03);
  const EvaluationReport one = evaluate(set, ctl, arc_foot(), IntegratorOptions{}, 1);
  auto same = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
  for (int t : {2, 4}) {
    const EvaluationReport many = evaluate(set, ctl, arc_foot(), IntegratorOptions{}, t);
    ASSERT_EQ(many.results.size(), one.results.size());
    for (std::size_t i = 0; i < one.results.size(); ++i) {
      const CaseResult &r = one.results[i], &q = many.results[i];
      EXPECT_EQ(r.steps_walked, q.steps_walked) << "case " << i << ", threads " << t;
      EXPECT_EQ(r.fell, q.fell);
      EXPECT_EQ(r.fall_reason, q.fall_reason);
      EXPECT_EQ(r.converged, q.converged);
      EXPECT_EQ(r.converged_at, q.converged_at);
      EXPECT_TRUE(same(r.final_change, q.final_change));
      EXPECT_TRUE(same(r.window_change, q.window_change));
      EXPECT_EQ(r.mean_abs_u, q.mean_abs_u);
      EXPECT_EQ(r.mean_step_period, q.mean_step_period);
      EXPECT_TRUE(r.final_state == q.final_state);
    }
    EXPECT_EQ(many.summary.successes, one.summary.successes);
    EXPECT_EQ(many.summary.success_rate, one.summary.success_rate);
    EXPECT_TRUE(same(many.summary.mean_converged_at, one.summary.mean_converged_at));
  }
}

TEST(EvaluationSet, OnSimdLanesEveryCaseAgreesWithTheScalarWalk) {
  // The shipped policy (a torque per step) at the learning tolerance, and a constant torque at the
  // default one: every lane count gives the scalar walk's outcome, to the integrator's rounding,
  // and the lane counts above 1 give the same bits.
  if (resolve_lanes(0) == 1) GTEST_SKIP() << "no SIMD lanes on this processor";
  IntegratorOptions learning;
  learning.rtol = 1e-8;
  learning.atol = 1e-10;
  const std::string policy = "policy:" + (test::source_dir() / "data/policies/arc-foot-ddpg-per.json").string();
  struct Loop {
    std::unique_ptr<Controller> ctl;
    IntegratorOptions iopt;
  };
  std::vector<Loop> loops;
  loops.push_back({make_closed_loop(policy, arc_foot(), learning, std::nullopt), learning});
  loops.push_back({std::make_unique<ConstantTorqueController>(0.03), IntegratorOptions{}});
  for (const Loop& loop : loops) {
    SCOPED_TRACE(loop.ctl->name());
    const EvaluationSet set = build_evaluation_set(arc_foot(), loop.iopt, small_set());
    const EvaluationReport scalar = evaluate(set, *loop.ctl, arc_foot(), loop.iopt, 2, {}, 1);
    EXPECT_EQ(scalar.lanes, 1);
    int walked = 0;
    std::optional<EvaluationReport> first;
    for (int lanes : allowed_lane_counts()) {
      if (lanes == 1) continue;
      const EvaluationReport r = evaluate(set, *loop.ctl, arc_foot(), loop.iopt, 2, {}, lanes);
      EXPECT_EQ(r.lanes, lanes);
      ASSERT_EQ(r.results.size(), scalar.results.size());
      for (std::size_t i = 0; i < r.results.size(); ++i) {
        SCOPED_TRACE("lanes " + std::to_string(lanes) + ", case " + set.cases[i].label);
        const CaseResult &a = r.results[i], &b = scalar.results[i];
        EXPECT_EQ(a.steps_walked, b.steps_walked);
        EXPECT_EQ(a.fall_reason, b.fall_reason);
        EXPECT_EQ(a.converged, b.converged);
        EXPECT_EQ(a.converged_at, b.converged_at);
        EXPECT_NEAR(a.mean_abs_u, b.mean_abs_u, 1e-10);
        EXPECT_NEAR(a.mean_step_period, b.mean_step_period, 1e-10);
        EXPECT_LE((a.final_state - b.final_state).cwiseAbs().maxCoeff(), 1e-9);
        walked += !b.fell;
        if (first) {  // another lane count: the same bits
          const CaseResult& c = first->results[i];
          EXPECT_EQ(a.mean_abs_u, c.mean_abs_u);
          EXPECT_TRUE(a.final_state == c.final_state);
        }
      }
      if (!first) first = r;
    }
    EXPECT_GE(walked, 3) << "the set should have cases that walk";
  }
}

TEST(EvaluationSet, ATorqueShowsInTheMeanTorque) {
  EvaluationSetOptions o = small_set();
  o.per_slope = 1;
  o.slopes = 1;
  o.include_table3 = false;
  o.steps = 5;
  const EvaluationSet set = build_evaluation_set(arc_foot(), IntegratorOptions{}, o);
  ConstantTorqueController ctl(0.05);
  const EvaluationReport r = evaluate(set, ctl, arc_foot(), IntegratorOptions{}, 2);
  ASSERT_EQ(r.results.size(), 1u);
  ASSERT_GT(r.results[0].steps_walked, 0);
  EXPECT_NEAR(r.results[0].mean_abs_u, 0.05, 1e-9);
  EXPECT_GT(r.results[0].mean_step_period, 0.3);
}

TEST(EvaluationSet, BadOptionsAreRejectedByName) {
  auto expect = [](auto edit, const std::string& needle) {
    EvaluationSetOptions o = small_set();
    edit(o);
    try {
      o.validate();
      ADD_FAILURE() << "accepted; expected " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect([](EvaluationSetOptions& o) { o.slopes = 0; }, "slopes");
  expect([](EvaluationSetOptions& o) { o.per_slope = -1; }, "per_slope");
  expect([](EvaluationSetOptions& o) { o.perturbation = -0.1; }, "perturbation");
  expect([](EvaluationSetOptions& o) { o.steps = 1; }, "steps");
  expect([](EvaluationSetOptions& o) { o.window = 41; }, "window");
  expect([](EvaluationSetOptions& o) { o.convergence_tol = 0; }, "convergence_tol");
  expect([](EvaluationSetOptions& o) { o.slope_max = 0.01; }, "slope_min");
}

}  // namespace
}  // namespace saunter::analysis
