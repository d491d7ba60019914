// The hybrid step: heel-strike detection (including the classic t = 0 trap), falls, walks.
#include "saunter/sim/step_map.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/walk.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;

class EveryIntegrator : public ::testing::TestWithParam<IntegratorKind> {
 protected:
  IntegratorOptions opts() const {
    IntegratorOptions o;
    o.kind = GetParam();
    return o;
  }
};

TEST_P(EveryIntegrator, HeelStrikeAtTheStartIsNotTaken) {
  // Garcia's gait starts with the guard decreasing (the swing leg moves back at first): a simulator
  // that accepts that crossing ends the step at t = 0.
  auto m = make_model("simplest");
  const StateVector s = vec({0.20031090049483, -0.19983247291764});
  const StateVector x0 = m->section_to_state(s, 0.009);
  ASSERT_DOUBLE_EQ(m->heel_strike_guard(x0), 0.0);
  ASSERT_LT(x0[2] + x0[3], 0.0) << "the guard must decrease at t = 0 for this test to bite";
  StepMap map(m, opts());
  PassiveController ctl;
  const StepResult r = map.step(s, 0.009, ctl);
  ASSERT_TRUE(r.walked());
  EXPECT_GT(r.duration, 3.0);
  EXPECT_LT(r.pre_impact[0], 0.0);  // the swing leg is in front at the heel strike
  EXPECT_NEAR(m->heel_strike_guard(r.pre_impact), 0.0, 1e-12);
}

TEST_P(EveryIntegrator, ArcFootHeelStrikeAtTheStartIsNotTaken) {
  auto m = make_model("arc-foot");
  // A start whose guard theta1 + theta2 decreases at t = 0 (dtheta1 + dtheta2 < 0).
  const StateVector s = vec({0.25, -1.2, 0.3});
  StepMap map(m, opts());
  PassiveController ctl;
  const StepResult r = map.step(s, 0.1, ctl);
  EXPECT_GT(r.duration, 0.1);
  if (r.walked()) {
    EXPECT_LT(r.pre_impact[0], 0.0);
  }
}

TEST_P(EveryIntegrator, TooSlowAStartWalksBackward) {
  StepMap simplest(make_model("simplest"), opts());
  PassiveController ctl;
  EXPECT_EQ(simplest.step(vec({0.2, -0.01}), 0.009, ctl).reason, FallReason::walked_backward);
  StepMap arc(make_model("arc-foot"), opts());
  const StepResult r = arc.step(vec({0.37, -0.05, 0.5}), 0.078, ctl);
  EXPECT_EQ(r.reason, FallReason::walked_backward);
  EXPECT_GT(r.pre_impact[0], 0.078);
}

TEST_P(EveryIntegrator, SwingLegThrownBackFallsOnItsFace) {
  // The swing leg swings backward, so no heel strike comes while the stance leg falls forward.
  StepMap map(make_model("arc-foot"), opts());
  PassiveController ctl;
  const StepResult r = map.step(vec({0.2, -1.5, -3.0}), 0.078, ctl);
  EXPECT_EQ(r.reason, FallReason::hip_too_low);
  EXPECT_NEAR(map.model().hip_height(r.pre_impact), map.model().default_min_hip_height(), 1e-9);
  EXPECT_LT(r.pre_impact[0], 0.0);
}

TEST_P(EveryIntegrator, LargeHipTorqueThrowsTheStanceLegBack) {
  // +u drives the swing leg forward and, through the hip, the stance leg back (docs/model.md).
  StepMap map(make_model("arc-foot"), opts());
  ConstantTorqueController ctl(25.0);
  const StepResult r = map.step(vec({0.37149, -1.24226, 2.97253}), 0.078, ctl);
  EXPECT_EQ(r.reason, FallReason::walked_backward);
  EXPECT_NEAR(r.pre_impact[2], 0.0, 1e-9);
}

TEST_P(EveryIntegrator, NoHeelStrikeBeforeTmaxIsReported) {
  IntegratorOptions o = opts();
  o.t_max = 0.05;
  StepMap map(make_model("arc-foot"), o);
  PassiveController ctl;
  const StepResult r = map.step(vec({0.37149, -1.24226, 2.97253}), 0.078, ctl);
  EXPECT_EQ(r.reason, FallReason::no_heel_strike);
  EXPECT_NEAR(r.duration, 0.05, 1e-12);
}

TEST_P(EveryIntegrator, CompassGaitWalks100StepsAtThreeDegrees) {
  auto m = make_model("compass-gait");
  const double slope = 3.0 * M_PI / 180.0;
  // 2% off the period-1 gait (docs/model.md gives the gait).
  const StateVector s = vec({0.27102868049905704 * 1.02, -1.0923835898842393 * 0.98, -0.37737394890586157 * 1.02});
  StepMap map(m, opts());
  PassiveController ctl;
  WalkOptions w;
  w.steps = 100;
  const WalkResult res = walk(map, s, slope, ctl, w);
  EXPECT_FALSE(res.fell()) << "fell at step " << res.steps.back().step << ": "
                           << to_string(res.steps.back().result.reason);
  EXPECT_EQ(res.steps_walked(), 100);
  // The gait is stable: the start's deviation has decayed.
  EXPECT_NEAR(res.steps.back().result.section[0], 0.27102868049905704, 1e-6);
}

TEST_P(EveryIntegrator, ConstantTorqueWorkMatchesTheEnergyBalance) {
  auto m = make_model("arc-foot");
  StepMap map(m, opts());
  ConstantTorqueController ctl(0.3);
  const double slope = 0.078;
  const StepResult r = map.step(vec({0.37149, -1.24226, 2.97253}), slope, ctl);
  ASSERT_TRUE(r.walked());
  // Over the swing, the change of mechanical energy is the actuator work.
  EXPECT_NEAR(m->energy(r.pre_impact, slope) - m->energy(r.start, slope), r.work, 1e-8);
  EXPECT_NEAR(r.effort, 0.09 * r.duration, 1e-10);
}

TEST_P(EveryIntegrator, TrajectorySamplesAreEvenlySpacedAndEndAtTheImpact) {
  class Times final : public TrajectorySink {
   public:
    void sample(double t, const StateVector&, double) override { t_.push_back(t); }
    std::vector<double> t_;
  } times;
  StepMap map(make_model("arc-foot"), opts());
  PassiveController ctl;
  Sampling s{0.01, &times};
  const StepResult r = map.step(vec({0.37149, -1.24226, 2.97253}), 0.078, ctl, 0, &s);
  ASSERT_GE(times.t_.size(), 3u);
  EXPECT_EQ(times.t_.front(), 0.0);
  EXPECT_DOUBLE_EQ(times.t_.back(), r.duration);
  for (std::size_t i = 1; i + 1 < times.t_.size(); ++i) EXPECT_NEAR(times.t_[i] - times.t_[i - 1], 0.01, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, EveryIntegrator,
                         ::testing::Values(IntegratorKind::fast, IntegratorKind::sundials),
                         [](const auto& info) { return to_string(info.param); });

TEST(StepMap, InvalidStartThrows) {
  StepMap map(make_model("arc-foot"));
  PassiveController ctl;
  EXPECT_THROW(map.step(vec({-0.1, -1.0, 1.0}), 0.05, ctl), std::invalid_argument);
}

TEST_P(EveryIntegrator, StepLimitEndsTheStepAsAnIntegratorFailure) {
  IntegratorOptions o = opts();
  o.max_steps = 5;
  StepMap map(make_model("arc-foot"), o);
  PassiveController ctl;
  EXPECT_EQ(map.step(vec({0.37149, -1.24226, 2.97253}), 0.078, ctl).reason, FallReason::integrator_failure);
}

TEST(IntegratorOptions, ValidateNamesTheField) {
  IntegratorOptions o;
  o.rtol = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.t_max = -1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  EXPECT_THROW(parse_integrator_kind("rk4"), std::invalid_argument);
}

}  // namespace
}  // namespace saunter
