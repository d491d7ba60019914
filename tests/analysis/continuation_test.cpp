#include "saunter/analysis/continuation.hpp"

#include <cmath>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

using test::vec;

const SpecialPoint* find(const ContinuationResult& r, SpecialKind kind, int period) {
  for (const auto& sp : r.special)
    if (sp.kind == kind && sp.period == period) return &sp;
  return nullptr;
}

TEST(Continuation, SimplestWalkerPeriodDoublingCascade) {
  StepMap map(make_model("simplest"));
  PassiveController ctl;
  ContinuationOptions o;
  o.slope_min = 0.005;
  o.slope_max = 0.0185;
  o.max_period = 4;
  const ContinuationResult r = continue_in_slope(map, ctl, vec({0.2003, -0.1998}), 0.009, o);
  ASSERT_GE(r.branches.size(), 3u);
  EXPECT_EQ(r.branches[0].period, 1);
  EXPECT_EQ(r.branches[1].period, 2);
  EXPECT_EQ(r.branches[2].period, 4);
  const SpecialPoint* pd1 = find(r, SpecialKind::period_doubling, 1);
  const SpecialPoint* pd2 = find(r, SpecialKind::period_doubling, 2);
  ASSERT_TRUE(pd1 && pd2);
  // Garcia et al.: period one is stable up to about 0.015, then the period-doubling cascade.
  EXPECT_NEAR(pd1->slope, 0.01509, 2e-4);
  EXPECT_GT(pd2->slope, pd1->slope);
  EXPECT_LT(pd2->slope, 0.0185);
  ASSERT_GE(r.cascade.size(), 3u);  // 1->2, 2->4 and the first doubling of period 4
  ASSERT_GE(r.feigenbaum_ratios.size(), 1u);
  EXPECT_GT(r.feigenbaum_ratios[0], 3.5);
  EXPECT_LT(r.feigenbaum_ratios[0], 6.5);

  // Located to 1e-8 in slope: det(DP + I) has opposite signs 2e-8 either side.
  NewtonOptions nw;
  auto pd_test = [&](double slope) {
    const FixedPoint fp = find_fixed_point(map, pd1->state, slope, ctl, nw);
    EXPECT_TRUE(fp.converged());
    return (Eigen::MatrixXd(fp.jacobian) + Eigen::MatrixXd::Identity(2, 2)).determinant();
  };
  EXPECT_LT(pd_test(pd1->slope - 2e-8) * pd_test(pd1->slope + 2e-8), 0.0);
  // The period-1 branch is stable below the doubling and unstable above it.
  for (const BranchPoint& p : r.branches[0].points) {
    if (std::abs(p.slope - pd1->slope) < 1e-6) continue;
    if (p.slope < 0.0185 && p.state[0] > 0.2) {
      EXPECT_EQ(p.floquet.stable, p.slope < pd1->slope) << p.slope;
    }
  }
  // Just past the doubling, the new period-2 gait is stable.
  EXPECT_TRUE(r.branches[1].points.front().floquet.stable);
}

TEST(Continuation, RimlessWheelBranchIsTheAnalyticOneAndEndsWhereItCannotVault) {
  auto m = std::make_shared<RimlessWheel>(RimlessWheelParameters{});
  const double alpha = m->parameters().alpha, gl = m->parameters().g / m->parameters().l;
  // Below gamma_min the steady post-impact speed cannot carry the hub over the top:
  // omega*^2 / 2 = (g/l)(1 - cos(alpha - gamma)).
  auto excess = [&](double g) {
    const double w = m->analytic_omega(g);
    return 0.5 * w * w - gl * (1.0 - std::cos(alpha - g));
  };
  double lo = 0.01, hi = 0.2;
  for (int i = 0; i < 100; ++i) (excess(0.5 * (lo + hi)) > 0 ? hi : lo) = 0.5 * (lo + hi);
  const double gamma_min = 0.5 * (lo + hi);

  StepMap map(m);
  PassiveController ctl;
  ContinuationOptions o;
  o.slope_min = 0.02;
  o.slope_max = 0.3;
  const ContinuationResult r = continue_in_slope(map, ctl, vec({1.0}), 0.1, o);
  ASSERT_EQ(r.branches.size(), 1u);
  const Branch& b = r.branches[0];
  EXPECT_GT(b.points.size(), 20u);
  EXPECT_NEAR(b.points.back().slope, 0.3, 1e-12);
  // The lower end is the end of existence, located close to the analytic slope.
  const SpecialPoint* fall = find(r, SpecialKind::fall, 1);
  ASSERT_NE(fall, nullptr);
  EXPECT_NEAR(fall->slope, gamma_min, 1e-6);
  EXPECT_NEAR(b.points.front().slope, fall->slope, 1e-12);
  for (const BranchPoint& p : b.points) {
    EXPECT_NEAR(p.state[0], m->analytic_omega(p.slope), 1e-8) << p.slope;
    if (p.slope > gamma_min + 0.01) {
      EXPECT_NEAR(p.floquet.multipliers[0].real(), m->analytic_multiplier(), 1e-8) << p.slope;
    }
  }
}

TEST(Continuation, BadInputThrows) {
  StepMap map(make_model("simplest"));
  PassiveController ctl;
  ContinuationOptions o;
  o.slope_min = 0.02;
  o.slope_max = 0.01;  // inverted
  EXPECT_THROW(continue_in_slope(map, ctl, vec({0.2, -0.2}), 0.009, o), std::invalid_argument);
  o.slope_min = 0.005;
  o.slope_max = 0.01;
  EXPECT_THROW(continue_in_slope(map, ctl, vec({0.2, -0.2, 0.0}), 0.009, o), std::invalid_argument);
  EXPECT_THROW(continue_in_slope(map, ctl, vec({0.2, -0.2}), 0.02, o), std::invalid_argument);
}

TEST(Continuation, ANonWalkingStartIsAReportedResult) {
  StepMap map(make_model("simplest"));
  PassiveController ctl;
  ContinuationOptions o;
  o.slope_min = 0.005;
  o.slope_max = 0.01;
  const ContinuationResult r = continue_in_slope(map, ctl, vec({0.2, -0.01}), 0.009, o);
  EXPECT_TRUE(r.branches.empty());
  ASSERT_EQ(r.special.size(), 1u);
  EXPECT_EQ(r.special[0].kind, SpecialKind::fall);
}

}  // namespace
}  // namespace saunter::analysis
