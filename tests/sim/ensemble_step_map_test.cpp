// The step map on SIMD lanes against the scalar fast path: per-lane agreement of every step
// (section state and step period to 1e-10, the same outcome and evaluation counts), falls, lane
// refill from a queue longer than the lanes, walks on the gait, and the --lanes values.
#include "saunter/sim/ensemble_step_map.hpp"

#include <map>

#include <gtest/gtest.h>

#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/energy_shaping_controller.hpp"
#include "saunter/control/linear_feedback_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/sim/walk.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::kArcGait;

std::vector<int> simd_lane_counts() {
  std::vector<int> v;
  for (int l : allowed_lane_counts())
    if (l > 1) v.push_back(l);
  return v;
}

// A spread of starts around the gait at 0.078: most walk, some fall (backwards, no heel strike).
std::vector<StateVector> starts(const WalkerModel& model, double slope, int count) {
  std::vector<StateVector> v;
  for (int j = 0; v.size() < static_cast<std::size_t>(count); ++j) {
    const StateVector s = test::vec({kArcGait[0] + 0.3 * ((j % 11) / 10.0 - 0.5), kArcGait[1] + 1.6 * ((j % 7) / 6.0 - 0.5),
                                     kArcGait[2] + 0.8 * ((j % 5) / 4.0 - 0.5)});
    if (!model.invalid_start(s, slope)) v.push_back(s);
  }
  return v;
}

TEST(EnsembleStepMap, EveryLaneMatchesTheScalarStep) {
  const ModelPtr model = make_model("arc-foot");
  const double slope = 0.078;
  StepMap scalar(model);
  PassiveController ctl;
  const std::vector<StateVector> s0 = starts(*model, slope, 53);  // not a multiple of any lane count
  std::vector<StepResult> ref;
  for (const StateVector& s : s0) ref.push_back(scalar.step(s, slope, ctl));
  std::map<FallReason, int> reasons;
  for (const StepResult& r : ref) ++reasons[r.reason];
  ASSERT_GE(reasons[FallReason::none], 20);
  ASSERT_GE(reasons.size(), 2u) << "the starts should include falls";

  for (int lanes : simd_lane_counts()) {
    EnsembleStepMap ens(model, {}, lanes);
    std::vector<StepResult> got(s0.size());
    std::vector<long> job(static_cast<std::size_t>(lanes), -1);
    std::size_t next = 0;
    ens.run(
        [&](int lane) -> std::optional<LaneStart> {
          if (next == s0.size()) return std::nullopt;
          job[static_cast<std::size_t>(lane)] = static_cast<long>(next);
          return LaneStart{s0[next++], slope};
        },
        [&](int lane, const StepResult& r) {
          got[static_cast<std::size_t>(job[static_cast<std::size_t>(lane)])] = r;
          return false;
        });
    ASSERT_EQ(next, s0.size());
    for (std::size_t i = 0; i < s0.size(); ++i) {
      SCOPED_TRACE("lanes " + std::to_string(lanes) + ", start " + std::to_string(i));
      ASSERT_EQ(got[i].reason, ref[i].reason);
      EXPECT_NEAR(got[i].duration, ref[i].duration, 1e-10);
      EXPECT_EQ(got[i].n_steps, ref[i].n_steps);
      EXPECT_EQ(got[i].n_evals, ref[i].n_evals);
      EXPECT_EQ(got[i].work, 0.0);
      EXPECT_LE((got[i].start - ref[i].start).cwiseAbs().maxCoeff(), 0.0);
      EXPECT_LE((got[i].pre_impact - ref[i].pre_impact).cwiseAbs().maxCoeff(), 1e-10);
      if (!ref[i].walked()) continue;
      EXPECT_LE((got[i].section - ref[i].section).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_NEAR(got[i].step_length, ref[i].step_length, 1e-10);
      EXPECT_NEAR(got[i].energy_loss, ref[i].energy_loss, 1e-10);
    }
  }
}

TEST(EnsembleStepMap, LanesRefillFromTheQueueAndWalksStayOnTheScalarWalk) {
  // More walkers than lanes, each walking a different number of steps on or near the gait, at two
  // slopes mixed in one ensemble.
  const ModelPtr model = make_model("arc-foot");
  PassiveController ctl;
  StepMap scalar(model);
  struct Job {
    StateVector s;
    double slope;
    int steps;
  };
  std::vector<Job> jobs;
  for (int j = 0; j < 37; ++j) {
    const StateVector s = test::vec({kArcGait[0], kArcGait[1] + 0.002 * (j % 5), kArcGait[2]});
    jobs.push_back({s, j % 3 == 0 ? 0.0781 : 0.078, 1 + (j * 7) % 23});
  }
  for (int lanes : simd_lane_counts()) {
    EnsembleStepMap ens(model, {}, lanes);
    std::vector<std::vector<StateVector>> got(jobs.size());
    std::vector<long> job(static_cast<std::size_t>(lanes), -1);
    std::size_t next = 0;
    int max_busy = 0, busy = 0;
    ens.run(
        [&](int lane) -> std::optional<LaneStart> {
          if (next == jobs.size()) return std::nullopt;
          job[static_cast<std::size_t>(lane)] = static_cast<long>(next);
          max_busy = std::max(max_busy, ++busy);
          const Job& jb = jobs[next++];
          return LaneStart{jb.s, jb.slope};
        },
        [&](int lane, const StepResult& r) {
          const auto j = static_cast<std::size_t>(job[static_cast<std::size_t>(lane)]);
          EXPECT_TRUE(r.walked());
          got[j].push_back(r.section);
          if (static_cast<int>(got[j].size()) < jobs[j].steps) return true;
          --busy;
          return false;
        });
    EXPECT_EQ(max_busy, lanes);
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      ASSERT_EQ(static_cast<int>(got[j].size()), jobs[j].steps) << "lanes " << lanes << ", job " << j;
      StateVector s = jobs[j].s;
      for (int k = 0; k < jobs[j].steps; ++k) {
        s = scalar.step(s, jobs[j].slope, ctl).section;
        EXPECT_LE((got[j][static_cast<std::size_t>(k)] - s).cwiseAbs().maxCoeff(), 1e-10)
            << "lanes " << lanes << ", job " << j << ", step " << k;
      }
    }
  }
}

TEST(EnsembleStepMap, WalkersUnderPerStepTorquesStayOnTheScalarWalk) {
  // A constant torque and per-step linear feedback (its torque set at each step start from the
  // section state), each walker with its own controller, several steps: section, period, work,
  // effort and counts as walk() on StepMap.
  const ModelPtr model = make_model("arc-foot");
  StepMap scalar(model);
  LinearFeedbackParameters lp;
  lp.u0 = 0.02;
  lp.gain = test::vec({0.5, -0.2, 0.1});
  lp.s_star = kArcGait;
  lp.u_max = 0.3;
  const LinearFeedbackController feedback(lp);
  const ConstantTorqueController constant(0.05);
  const int steps = 9;
  struct Job {
    StateVector s;
    double slope;
    const Controller* proto;
  };
  std::vector<Job> jobs;
  for (int j = 0; j < 27; ++j) {
    const StateVector s = test::vec({kArcGait[0] + 0.004 * (j % 3), kArcGait[1] + 0.01 * (j % 5 - 2), kArcGait[2]});
    jobs.push_back({s, 0.07 + 0.001 * (j % 4), j % 2 ? static_cast<const Controller*>(&feedback) : &constant});
  }
  std::vector<std::vector<StepResult>> ref(jobs.size());
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const auto ctl = jobs[j].proto->clone();
    WalkOptions w;
    w.steps = steps;
    for (const WalkStep& ws : walk(scalar, jobs[j].s, jobs[j].slope, *ctl, w).steps) ref[j].push_back(ws.result);
  }
  for (int lanes : simd_lane_counts()) {
    EnsembleStepMap ens(model, {}, lanes, /*controlled=*/true);
    std::vector<std::unique_ptr<Controller>> ctls(jobs.size());
    std::vector<std::vector<StepResult>> got(jobs.size());
    std::vector<long> job(static_cast<std::size_t>(lanes), -1);
    std::size_t next = 0;
    ens.run(
        [&](int lane) -> std::optional<LaneStart> {
          if (next == jobs.size()) return std::nullopt;
          job[static_cast<std::size_t>(lane)] = static_cast<long>(next);
          ctls[next] = jobs[next].proto->clone();
          const Job& jb = jobs[next];
          return LaneStart{jb.s, jb.slope, ctls[next++].get()};
        },
        [&](int lane, const StepResult& r) {
          auto& g = got[static_cast<std::size_t>(job[static_cast<std::size_t>(lane)])];
          g.push_back(r);
          return static_cast<int>(g.size()) < steps;
        },
        /*from_post_impact=*/true);
    double max_work = 0.0;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      ASSERT_EQ(got[j].size(), ref[j].size()) << "lanes " << lanes << ", job " << j;
      for (std::size_t k = 0; k < ref[j].size(); ++k) {
        SCOPED_TRACE("lanes " + std::to_string(lanes) + ", job " + std::to_string(j) + ", step " + std::to_string(k));
        const StepResult &a = got[j][k], &b = ref[j][k];
        ASSERT_EQ(a.reason, b.reason);
        EXPECT_NEAR(a.duration, b.duration, 1e-10);
        EXPECT_NEAR(a.work, b.work, 1e-10);
        EXPECT_NEAR(a.effort, b.effort, 1e-10);
        EXPECT_EQ(a.n_steps, b.n_steps);
        // A later step starts on the heel strike just located, where the guard is zero to
        // rounding: its sign there may differ and cost one side a dense output (3 evaluations).
        if (k == 0) {
          EXPECT_EQ(a.n_evals, b.n_evals);
        }
        if (b.walked()) {
          EXPECT_LE((a.section - b.section).cwiseAbs().maxCoeff(), 1e-10);
        }
        max_work = std::max(max_work, std::abs(b.work));
      }
    }
    EXPECT_GT(max_work, 1e-3) << "the torques should do work";
  }
  // The passive map refuses a walker with a torque; a torque that varies in a step is not taken.
  if (const int lanes = resolve_lanes(0); lanes > 1) {
    EnsembleStepMap passive(model, {}, lanes);
    auto ctl = constant.clone();
    bool given = false;
    EXPECT_THROW(passive.run(
                     [&](int) -> std::optional<LaneStart> {
                       if (given) return std::nullopt;
                       given = true;
                       return LaneStart{kArcGait, 0.078, ctl.get()};
                     },
                     [](int, const StepResult&) { return false; }),
                 std::invalid_argument);
  }
}

TEST(EnsembleStepMap, SupportsPassiveArcFootWalkersOnTheFastIntegrator) {
  const ModelPtr arc = make_model("arc-foot"), simplest = make_model("simplest");
  PassiveController passive;
  ConstantTorqueController torque(0.1);
  const EnergyShapingController shaping(arc, EnergyShapingParameters{});
  IntegratorOptions sundials;
  sundials.kind = IntegratorKind::sundials;
  const int lanes = resolve_lanes(0);
  if (lanes == 1) GTEST_SKIP() << "no SIMD lanes on this processor";
  EXPECT_TRUE(EnsembleStepMap::supports(*arc, passive, {}, lanes));
  EXPECT_TRUE(EnsembleStepMap::supports(*make_model("compass-gait"), passive, {}, lanes));
  EXPECT_FALSE(EnsembleStepMap::supports(*arc, passive, {}, 1));
  EXPECT_TRUE(EnsembleStepMap::supports(*arc, torque, {}, lanes));  // held over each step
  EXPECT_FALSE(EnsembleStepMap::supports(*arc, shaping, {}, lanes));  // varies within a step
  EXPECT_FALSE(EnsembleStepMap::supports(*simplest, passive, {}, lanes));
  EXPECT_FALSE(EnsembleStepMap::supports(*arc, passive, sundials, lanes));
  EXPECT_THROW(EnsembleStepMap(simplest, {}, lanes), std::invalid_argument);
}

TEST(EnsembleStepMap, LaneCountsAreValidated) {
  EXPECT_NO_THROW(validate_lanes(0));
  EXPECT_NO_THROW(validate_lanes(1));
  for (int l : allowed_lane_counts()) EXPECT_NO_THROW(validate_lanes(l));
  for (int bad : {-1, 3, 5, 1000}) {
    try {
      validate_lanes(bad);
      ADD_FAILURE() << "lanes " << bad << " accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(e.field(), "lanes");
      EXPECT_NE(std::string(e.what()).find("0 (auto)"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(resolve_lanes(1), 1);
  EXPECT_GE(resolve_lanes(0), 1);
}

}  // namespace
}  // namespace saunter
