// dP/dt and dT/dt along a direction of the model's parameters (step_with_parameter_jacobian)
// against central differences of the step map over models moved along the direction.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;

IntegratorOptions tight() {
  IntegratorOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

// The exact derivative against Richardson-extrapolated central differences of the step map over
// models moved along d, (4 D(h/2) - D(h)) / 3 with h = 1e-4: the truncation is O(h^4) (J1 = 0.01
// needs that: its plain central difference is off by 5e-4) and the integrator's rounding 1e-12 / h.
void expect_matches_central_differences(const ModelPtr& model, const StateVector& s, double slope, Controller& ctl,
                                        const std::string& direction) {
  const ParameterDirection d = ParameterDirection::parse(direction);
  StepMap map(model, tight());
  const StepJacobian J = map.step_with_parameter_jacobian(s, slope, d, ctl);
  ASSERT_TRUE(J.result.walked()) << direction;
  auto central = [&](double h, StateVector& dP, double& dT) {
    StepMap plus(model->moved_along(d, h), tight()), minus(model->moved_along(d, -h), tight());
    const StepResult a = plus.step(s, slope, ctl), b = minus.step(s, slope, ctl);
    ASSERT_TRUE(a.walked() && b.walked()) << direction;
    dP = (a.section - b.section) / (2 * h);
    dT = (a.duration - b.duration) / (2 * h);
  };
  StateVector d1, d2;
  double t1 = 0, t2 = 0;
  central(1e-4, d1, t1);
  central(5e-5, d2, t2);
  const StateVector fd = (4 * d2 - d1) / 3;
  EXPECT_LT((J.dP_dparam - fd).cwiseAbs().maxCoeff(), 1e-6) << direction << "\n" << J.dP_dparam.transpose() << "\n" << fd.transpose();
  EXPECT_NEAR(J.dT_dparam, (4 * t2 - t1) / 3, 1e-6) << direction;
  // The derivative is not trivially small: the check can fail.
  EXPECT_GT(J.dP_dparam.cwiseAbs().maxCoeff(), 1e-3) << direction;
  // The other Jacobians are those of step_with_jacobian() (to the integration tolerance: the extra
  // column enters the step-size control).
  const StepJacobian K = map.step_with_jacobian(s, slope, ctl);
  EXPECT_LT((J.dP_ds - K.dP_ds).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((J.dP_dslope - K.dP_dslope).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(K.dP_dparam.size(), 0);
}

TEST(StepParameterJacobian, ArcFootEveryParameterAndTheFootRadiusAtFixedLegLength) {
  const ModelPtr m = make_model("arc-foot");
  const StateVector s = vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});
  PassiveController passive;
  // l2 = l1 + c holds along each direction, so l1, l2 and c move in pairs.
  for (const char* d : {"r", "m1", "m2", "J1", "g", "c,l1:-1", "l1,l2:1", "l2,l1:1", "r,l2:-1,l1:-1"})
    expect_matches_central_differences(m, s, 0.078, passive, d);
  ConstantTorqueController torque(0.3);
  expect_matches_central_differences(m, s, 0.078, torque, "r,l2:-1,l1:-1");
}

TEST(StepParameterJacobian, CompassGaitOverTheHipMassAndLegGeometry) {
  const ModelPtr m = make_model("compass-gait");
  PassiveController ctl;
  StepMap map(m, tight());
  const double slope = 0.05;
  const auto fp = analysis::find_fixed_point(map, m->plausible_section_box(slope).lo * 0.5 + m->plausible_section_box(slope).hi * 0.5, slope, ctl);
  const StateVector s = fp.converged() ? fp.state : vec({0.2, -1.1, 0.3});
  for (const char* d : {"m2", "m1", "c,l1:-1", "g"}) expect_matches_central_differences(m, s, slope, ctl, d);
}

TEST(StepParameterJacobian, RefusesUnknownParametersNamingTheAllowedOnes) {
  PassiveController ctl;
  StepMap arc(make_model("arc-foot"));
  const StateVector s = vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});
  try {
    arc.step_with_parameter_jacobian(s, 0.078, ParameterDirection::parse("radius"), ctl);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "parameter radius: the arc-foot model has no such parameter (allowed: m1, m2, r, l1, l2, c, J1, g)");
  }
  StepMap simplest(make_model("simplest"));
  try {
    simplest.step_with_parameter_jacobian(vec({0.2, -0.2}), 0.009, ParameterDirection::parse("r"), ctl);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "parameter r: the simplest model has no such parameter (allowed: none)");
  }
  EXPECT_THROW((void)make_model("rimless")->moved_along(ParameterDirection::parse("m1"), 0.1), std::invalid_argument);
  IntegratorOptions sundials;
  sundials.kind = IntegratorKind::sundials;
  StepMap cv(make_model("arc-foot"), sundials);
  EXPECT_THROW(cv.step_with_parameter_jacobian(s, 0.078, ParameterDirection::parse("r"), ctl), std::invalid_argument);
}

TEST(StepParameterJacobian, MovedModelsValidateTheirParameters) {
  const ModelPtr m = make_model("arc-foot");
  try {
    (void)m->moved_along(ParameterDirection::parse("r"), -0.5);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "parameter r = -0.2: must be finite and >= 0");
  }
  // l2 alone breaks l2 = l1 + c.
  EXPECT_THROW((void)m->moved_along(ParameterDirection::parse("l2"), 0.1), std::invalid_argument);
  const auto moved = m->moved_along(ParameterDirection::parse("r,l2:-1,l1:-1"), 0.1);
  EXPECT_DOUBLE_EQ(moved->parameters_json()["r"].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(moved->parameters_json()["l"].get<double>(), 1.0);
  EXPECT_EQ(moved->name(), "arc-foot");
  EXPECT_EQ(make_model("compass-gait")->moved_along(ParameterDirection::parse("m2"), 1.0)->name(), "compass-gait");
}

}  // namespace
}  // namespace saunter
