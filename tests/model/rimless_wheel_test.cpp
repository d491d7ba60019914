#include "saunter/model/rimless_wheel.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/sim/step_map.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

TEST(RimlessWheel, AnalyticFixedPointMapsToItself) {
  for (double alpha : {0.2, 0.3926990816987241, 0.6}) {
    RimlessWheelParameters p;
    p.alpha = alpha;
    auto m = std::make_shared<RimlessWheel>(p);
    for (auto kind : {IntegratorKind::fast, IntegratorKind::sundials}) {
      IntegratorOptions o;
      o.kind = kind;
      o.rtol = 1e-12;
      o.atol = 1e-14;
      StepMap map(m, o);
      PassiveController ctl;
      const double slope = 0.5 * alpha;
      const StateVector s = test::vec({m->analytic_omega(slope)});
      const StepResult r = map.step(s, slope, ctl);
      ASSERT_TRUE(r.walked());
      EXPECT_NEAR(r.section[0], s[0], 1e-10 * s[0]) << "alpha " << alpha << " " << to_string(kind);
      EXPECT_NEAR(r.step_length, 2 * std::sin(alpha), 1e-15);
    }
  }
}

TEST(RimlessWheel, TooSlowAStartRollsBack) {
  auto m = std::make_shared<RimlessWheel>(RimlessWheelParameters{});
  StepMap map(m);
  PassiveController ctl;
  const StepResult r = map.step(test::vec({0.05}), 0.05, ctl);
  EXPECT_EQ(r.reason, FallReason::walked_backward);
}

TEST(RimlessWheel, ValidatesAlpha) {
  RimlessWheelParameters p;
  p.alpha = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.alpha = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace saunter
