// The fair energy baseline over slopes: E_ref follows the passive gait of each slope, so the
// passive gait stays a fixed point of the closed loop at every slope of the range (a reference
// taken at one slope does not), its slope derivative is exact, and the gain-scheduled law walks
// where the fixed-reference law of the old baseline falls.
#include <cmath>

#include <gtest/gtest.h>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/energy_baseline.hpp"
#include "saunter/analysis/finite_difference_jacobian.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/control/energy_shaping_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/step_map.hpp"

namespace saunter::analysis {
namespace {

TEST(EnergyBaseline, ThePassiveGaitOfEverySlopeIsAFixedPointOfTheScheduledLaw) {
  const ModelPtr m = make_model("arc-foot");
  const auto ctl = make_closed_loop("energy:k=0.5", m, {}, std::nullopt);
  const auto* e = dynamic_cast<const EnergyShapingController*>(ctl.get());
  ASSERT_NE(e, nullptr);
  ASSERT_NE(e->schedule(), nullptr);
  StepMap map(m);
  PassiveController passive;
  for (double slope : {0.03, 0.0613, 0.11}) {  // on and between the schedule's grid slopes
    const auto gait = passive_gait(m, slope, {});
    ASSERT_TRUE(gait);
    const double eref = m->energy(m->section_to_state(gait->state, slope), slope);
    EXPECT_NEAR(e->reference_energy(slope), eref, 2e-6 * eref) << slope;
    auto c = ctl->clone();
    // The closed loop's step map is smooth to about 1e-11 at the default tolerance (its own error
    // is up to 4e-10): Newton's residual can stall at 1-5e-11 (at 1 or 2 of 41 slopes in
    // 0.02-0.14, which ones depending on the step-size controller), so 1e-10 here.
    NewtonOptions no;
    no.tolerance = 1e-10;
    const FixedPoint fp = find_fixed_point(map, gait->state, slope, *c, no);
    ASSERT_TRUE(fp.converged()) << slope << ": " << fp.message << ", residual " << fp.residual;
    EXPECT_LT((fp.state - gait->state).cwiseAbs().maxCoeff(), 1e-5) << slope;
  }
  // The old baseline, E_ref of the 0.078 gait at every slope, pushes the 0.11 gait off its cycle.
  const auto fixed = make_closed_loop("energy:k=0.5,ref=0.078", m, {}, std::nullopt);
  const auto gait = passive_gait(m, 0.11, {});
  const StepResult r = map.step(gait->state, 0.11, *fixed);
  EXPECT_GT(r.effort, 1e-4);
}

TEST(EnergyBaseline, ScheduledLawSlopeDerivativeAgreesWithFiniteDifferences) {
  const ModelPtr m = make_model("arc-foot");
  const auto ctl = make_closed_loop("energy:k=0.5", m, {}, std::nullopt);
  const auto gait = passive_gait(m, 0.0613, {});
  StateVector x = m->section_to_state(gait->state + StateVector::Constant(3, 0.02), 0.0613);
  StateVector du_dx;
  double du_dslope = 0;
  ctl->torque_gradient(0.0, x, 0.0613, du_dx, du_dslope);
  const double h = 1e-6;
  EXPECT_NEAR(du_dslope, (ctl->torque(0.0, x, 0.0613 + h) - ctl->torque(0.0, x, 0.0613 - h)) / (2 * h),
              1e-6 * std::max(1.0, std::abs(du_dslope)));
  EXPECT_GT(std::abs(du_dslope), 1e-3);  // the schedule moves with the slope
}

TEST(EnergyBaseline, GainScheduledEnergyBestWalksWhereTheFixedReferenceLawFalls) {
  const ModelPtr m = make_model("arc-foot");
  EvaluationSetOptions so;
  so.slopes = 4;
  so.per_slope = 3;
  so.steps = 60;
  so.include_table3 = false;
  const EvaluationSet set = build_evaluation_set(m, {}, so);
  auto rate = [&](const std::string& spec) {
    const auto c = make_closed_loop(spec, m, {}, std::nullopt);  // a job spanning slopes: no slope given
    return evaluate(set, *c, m, {}, 2).summary.success_rate;
  };
  const double best = rate("energy-best:umax=0.5"), fixed = rate("energy:k=0.5,ref=0.078,umax=0.5");
  EXPECT_GE(best, 0.9);
  EXPECT_LT(fixed, 0.5);
}

}  // namespace
}  // namespace saunter::analysis
