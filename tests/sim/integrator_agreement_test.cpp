// The fast path and SUNDIALS are two independent integrations of the same swing phase: their step
// maps must agree to 1e-8. Against DOP853 at rtol 1e-13, CVODES's Adams method at rtol 1e-10 errs by
// up to 1.2e-8 per step on the Table 3 walks, DOP853 at 1e-10 by up to 4e-9, CVODES at 1e-11 by 7e-10
// (docs/performance.md), so the reference runs one decade tighter: the comparison is then about the
// two implementations rather than about CVODES's looser error control.
#include <gtest/gtest.h>

#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/step_map.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;

void expect_agree(const std::string& model, const StateVector& s, double slope, Controller& ctl) {
  auto m = make_model(model);
  IntegratorOptions fast, ref;
  ref.kind = IntegratorKind::sundials;
  ref.rtol = 1e-11;
  StepMap a(m, fast), b(m, ref);
  StateVector sa = s, sb = s;
  for (int k = 0; k < 5; ++k) {
    const StepResult ra = a.step(sa, slope, ctl), rb = b.step(sb, slope, ctl);
    ASSERT_EQ(ra.reason, rb.reason) << model << " step " << k;
    if (!ra.walked()) return;
    EXPECT_LT((ra.section - rb.section).cwiseAbs().maxCoeff(), 1e-8) << model << " step " << k;
    EXPECT_NEAR(ra.duration, rb.duration, 1e-8) << model << " step " << k;
    EXPECT_NEAR(ra.step_length, rb.step_length, 1e-8) << model << " step " << k;
    sa = ra.section;
    sb = ra.section;  // compare the maps, not the accumulated trajectories
  }
}

TEST(IntegratorAgreement, ArcFootTable3States) {
  PassiveController passive;
  for (const auto& t3 : table3_states()) expect_agree("arc-foot", t3.section, t3.slope, passive);
  ConstantTorqueController torque(0.2);
  expect_agree("arc-foot", table3_states()[0].section, 0.078, torque);
}

TEST(IntegratorAgreement, CompassGaitAndSimplestWalker) {
  PassiveController passive;
  expect_agree("compass-gait", vec({0.2710, -1.0924, -0.3774}), 3.0 * M_PI / 180.0, passive);
  expect_agree("simplest", vec({0.2003, -0.1998}), 0.009, passive);
  expect_agree("rimless", vec({1.0}), 0.1, passive);
}

TEST(IntegratorAgreement, FastPathAtDefaultToleranceIsWithin1e9OfATightSolution) {
  auto m = make_model("arc-foot");
  IntegratorOptions tight;
  tight.rtol = 1e-13;
  tight.atol = 1e-15;
  StepMap a(m), b(m, tight);
  PassiveController ctl;
  for (const auto& t3 : table3_states()) {
    const StepResult ra = a.step(t3.section, t3.slope, ctl), rb = b.step(t3.section, t3.slope, ctl);
    ASSERT_TRUE(ra.walked() && rb.walked());
    EXPECT_LT((ra.section - rb.section).cwiseAbs().maxCoeff(), 1e-9) << t3.name;
    EXPECT_NEAR(ra.duration, rb.duration, 1e-10) << t3.name;
  }
}

}  // namespace
}  // namespace saunter
