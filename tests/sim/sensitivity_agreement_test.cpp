// The step-map Jacobians from two independent sensitivity integrations: the fast path (DOP853 on the
// state augmented with the variational equations) and CVODES forward sensitivity analysis (Adams,
// fixed-point iteration, simultaneous corrector, sensitivities in the error test). Saltation and the
// impact Jacobian are shared (StepMap), so this checks the swing-phase sensitivities.
//
// Tolerances: CVODES's Adams method at rtol 1e-10 has a global error of about 1e-8 on these swing
// phases (docs/performance.md; its Jacobians here err by up to 7e-9), the size of the bound checked
// here, so the CVODES side runs at rtol 1e-12, atol 1e-14, where its Jacobians are within 2e-11 of
// DOP853's at rtol 1e-13. The fast path runs at its default (rtol 1e-10, atol 1e-12), as it is used;
// its own error (up to 1.4e-9, arc-foot with torque) is what the measured discrepancies below show.
// Largest discrepancy over all entries of dP/ds, dP/du, dP/dslope, dT/ds, dT/du, dT/dslope (also
// recorded as test properties): arc-foot passive 3.1e-10, arc-foot u = 0.3 1.4e-9, simplest walker
// 4.0e-10, compass gait 1.3e-10, rimless wheel 2.6e-10.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "saunter/sim/step_map.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;

constexpr double kAgreement = 1e-8;

IntegratorOptions cvodes_reference() {
  IntegratorOptions o;
  o.kind = IntegratorKind::sundials;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

double max_abs(const StateMatrix& a, const StateMatrix& b) { return (a - b).cwiseAbs().maxCoeff(); }

void expect_jacobians_agree(const ModelPtr& m, const StateVector& s, double slope, Controller& ctl,
                            const std::string& what) {
  IntegratorOptions fast;
  fast.kind = IntegratorKind::fast;
  StepMap a(m, fast), b(m, cvodes_reference());
  const StepJacobian Ja = a.step_with_jacobian(s, slope, ctl);
  const StepJacobian Jb = b.step_with_jacobian(s, slope, ctl);
  ASSERT_TRUE(Ja.result.walked()) << what;
  ASSERT_TRUE(Jb.result.walked()) << what;
  const double e_ds = max_abs(Ja.dP_ds, Jb.dP_ds);
  const double e_du = max_abs(Ja.dP_du, Jb.dP_du);
  const double e_dslope = max_abs(Ja.dP_dslope, Jb.dP_dslope);
  const double e_dT = max_abs(Ja.dT_ds, Jb.dT_ds);
  EXPECT_LT(e_ds, kAgreement) << what << "\nfast\n" << Ja.dP_ds << "\ncvodes\n" << Jb.dP_ds;
  EXPECT_LT(e_du, kAgreement) << what;
  EXPECT_LT(e_dslope, kAgreement) << what;
  EXPECT_LT(e_dT, kAgreement) << what;
  EXPECT_NEAR(Ja.dT_du, Jb.dT_du, kAgreement) << what;
  EXPECT_NEAR(Ja.dT_dslope, Jb.dT_dslope, kAgreement) << what;
  EXPECT_NEAR(Ja.result.duration, Jb.result.duration, kAgreement) << what;
  const double worst = std::max({e_ds, e_du, e_dslope, e_dT, std::abs(Ja.dT_du - Jb.dT_du),
                                 std::abs(Ja.dT_dslope - Jb.dT_dslope)});
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", worst);
  ::testing::Test::RecordProperty(what, buf);  // in the XML report (--gtest_output=xml)
}

TEST(SensitivityAgreement, ArcFootStableGaitPassiveAndWithTorque) {
  auto m = make_model("arc-foot");
  const StateVector s = vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});
  PassiveController passive;
  expect_jacobians_agree(m, s, 0.078, passive, "arc-foot passive");
  ConstantTorqueController torque(0.3);
  expect_jacobians_agree(m, s, 0.078, torque, "arc-foot u=0.3");
}

TEST(SensitivityAgreement, SimplestWalker) {
  PassiveController passive;
  expect_jacobians_agree(make_model("simplest"), vec({0.20031090049483, -0.19983247291764}), 0.009, passive,
                         "simplest");
}

TEST(SensitivityAgreement, CompassGait) {
  PassiveController passive;
  expect_jacobians_agree(make_model("compass-gait"),
                         vec({0.27102868049905704, -1.0923835898842393, -0.37737394890586157}),
                         3.0 * M_PI / 180.0, passive, "compass-gait");
}

TEST(SensitivityAgreement, RimlessWheelCvodesMultiplierIsCosSquaredTwoAlpha) {
  auto m = std::make_shared<RimlessWheel>(RimlessWheelParameters{});
  const double slope = 0.1;
  PassiveController passive;
  expect_jacobians_agree(m, vec({m->analytic_omega(slope)}), slope, passive, "rimless");
  StepMap b(m, cvodes_reference());
  const StepJacobian J = b.step_with_jacobian(vec({m->analytic_omega(slope)}), slope, passive);
  ASSERT_TRUE(J.result.walked());
  EXPECT_NEAR(J.dP_ds(0, 0), m->analytic_multiplier(), 1e-10);
}

}  // namespace
}  // namespace saunter
