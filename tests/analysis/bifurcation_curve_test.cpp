// The two-parameter curves of the arc-foot walker in (slope, foot radius at leg length 1): through
// the one-parameter detections of continue_in_slope at eight radii, with the critical multiplier
// on its condition along the curve.
#include "saunter/analysis/bifurcation_curve.hpp"

#include <cmath>
#include <complex>
#include <optional>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "saunter/analysis/continuation.hpp"
#include "saunter/analysis/design_map.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/step_map.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

// The seed walker's period-1 gait at slope 0.078, a start guess for the fixed points.
const StateVector kSeedGait = test::vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});

CurveOptions radius_options() {
  CurveOptions o;
  o.direction = ParameterDirection::parse("r,l2:-1,l1:-1");
  o.param_min = 0.05;
  o.param_max = 0.45;
  o.slope_min = 0.005;
  o.slope_max = 0.25;
  return o;
}

// The curve's slope at parameter value p (linear between the two points around it), or NaN.
double slope_at(const BifurcationCurve& c, double p, StateVector* state = nullptr) {
  for (std::size_t i = 1; i < c.points.size(); ++i) {
    const auto &a = c.points[i - 1], &b = c.points[i];
    if ((a.param - p) * (b.param - p) > 0 || a.param == b.param) continue;
    const double w = (p - a.param) / (b.param - a.param);
    if (state) *state = a.state + w * (b.state - a.state);
    return a.slope + w * (b.slope - a.slope);
  }
  return NAN;
}

// The period-1 PD curve from the seed walker's PD (slope 0.1399, r = 0.3), shared by the tests.
const BifurcationCurve& pd_curve(std::vector<Codim2Point>* codim2 = nullptr) {
  static std::vector<Codim2Point> c2;
  static const BifurcationCurve c = [] {
    const ModelPtr m = make_model("arc-foot");
    StepMap map(m);
    PassiveController ctl;
    ContinuationOptions co;
    co.slope_min = 0.12, co.slope_max = 0.16, co.max_period = 1, co.locate_tolerance = 1e-10;
    const auto fp = find_fixed_point(map, kSeedGait, 0.078, ctl);
    const auto one = continue_in_slope(map, ctl, fp.state, 0.13, co);
    // The slope range reaches 0.3 so that the curve passes the radius where it turns back and
    // the 1:2 resonance beyond it.
    for (const auto& sp : one.special)
      if (sp.kind == SpecialKind::period_doubling)
        return continue_bifurcation_curve(m, {}, CurveKind::period_doubling, sp.state, sp.slope, radius_options(), c2, 1);
    return BifurcationCurve{};
  }();
  if (codim2) *codim2 = c2;
  return c;
}

TEST(BifurcationCurve, PeriodDoublingCurveHasTheCriticalMultiplierAtMinusOne) {
  const auto& c = pd_curve();
  ASSERT_GT(c.points.size(), 10u) << c.end_first << " / " << c.end_last;
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : c.points) {
    EXPECT_LT(p.critical, 1e-8) << "slope " << p.slope << " r " << p.param;
    // Some multiplier is -1 to 1e-8, checked from the multipliers themselves.
    double best = INFINITY;
    for (const auto& mu : p.floquet.multipliers) best = std::min(best, std::abs(mu + 1.0));
    EXPECT_LT(best, 1e-8);
    lo = std::min(lo, p.param), hi = std::max(hi, p.param);
  }
  EXPECT_LT(lo, 0.06) << c.end_first;
  EXPECT_GT(hi, 0.33) << c.end_last;
}

// The PD normal-form coefficient c against the period-2 branch it predicts (a second method): at a
// slope just off the PD where the period-1 multiplier is -(1 + beta) with beta / c > 0, the
// period-2 orbit lies at eta^2 = beta / c along the critical eigenvector q (unit), eta measured by
// the left eigenvector p (<p, q> = 1). The half difference of the orbit's two points cancels the
// quadratic terms, so beta / eta^2 recovers c to O(beta).
struct BranchCheck {
  double c_branch = NAN;
  double side = 0;  // which side of the PD slope the period-2 orbit lies on
};

BranchCheck period_two_branch(const CurvePoint& pt, double dslope) {
  const ModelPtr base = make_model("arc-foot");
  const CurveOptions o = radius_options();
  StepMap map(base->moved_along(o.direction, pt.param - 0.3));
  PassiveController ctl;
  for (double side : {1.0, -1.0}) {
    const auto fp = find_fixed_point(map, pt.state, pt.slope + side * dslope, ctl);
    if (!fp.converged()) continue;
    Eigen::EigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(fp.jacobian)), et(Eigen::MatrixXd(fp.jacobian.transpose()));
    Eigen::Index i = 0, j = 0;
    for (Eigen::Index k = 1; k < es.eigenvalues().size(); ++k) {
      if (std::abs(es.eigenvalues()[k] + 1.0) < std::abs(es.eigenvalues()[i] + 1.0)) i = k;
      if (std::abs(et.eigenvalues()[k] + 1.0) < std::abs(et.eigenvalues()[j] + 1.0)) j = k;
    }
    const double beta = -(1.0 + es.eigenvalues()[i].real());
    if (beta / pt.pd_coefficient <= 0) continue;
    const Eigen::VectorXd q = es.eigenvectors().col(i).real().normalized();
    Eigen::VectorXd p = et.eigenvectors().col(j).real();
    p /= p.dot(q);
    NewtonOptions two;
    two.period = 2;
    const double amp = std::sqrt(beta / pt.pd_coefficient);
    const auto orbit = find_fixed_point(map, StateVector(fp.state + amp * q), pt.slope + side * dslope, ctl, two);
    if (!orbit.converged() || orbit.orbit.size() != 2) continue;
    const double eta = 0.5 * (p.dot(orbit.orbit[0] - fp.state) - p.dot(orbit.orbit[1] - fp.state));
    if (std::abs(eta) < 0.3 * amp) continue;  // Newton went back to the period-1 gait
    return {beta / (eta * eta), side};
  }
  return {};
}

TEST(BifurcationCurve, PdNormalFormCoefficientPredictsThePeriodTwoBranch) {
  std::vector<Codim2Point> codim2;
  const auto& c = pd_curve(&codim2);
  // One supercritical point (the lower PD branch, r about 0.2) and one subcritical (past the 1:2
  // resonance on the way back, r about 0.35); the coefficient is defined at every other point.
  const CurvePoint *super = nullptr, *sub = nullptr;
  bool past_resonance = false;
  for (const auto& p : c.points) {
    if (!std::isfinite(p.pd_coefficient)) continue;
    if (!super && p.param > 0.2) super = &p;
    if (p.slope > 0.215) past_resonance = true;
    if (past_resonance && !sub && p.param < 0.35) sub = &p;
  }
  ASSERT_NE(super, nullptr);
  ASSERT_NE(sub, nullptr);
  EXPECT_GT(super->pd_coefficient, 0) << "r " << super->param;
  EXPECT_LT(sub->pd_coefficient, 0) << "r " << sub->param;
  for (const CurvePoint* pt : {super, sub}) {
    const BranchCheck b = period_two_branch(*pt, 2e-5);
    ASSERT_TRUE(std::isfinite(b.c_branch)) << "r " << pt->param;
    EXPECT_NEAR(b.c_branch, pt->pd_coefficient, 0.02 * std::abs(pt->pd_coefficient)) << "r " << pt->param;
  }
  // The coefficient changes sign only through the pole at the 1:2 resonance, so no generalised
  // period doubling is reported on this curve.
  for (const auto& x : codim2) EXPECT_NE(x.kind, Codim2Kind::generalized_period_doubling) << x.param;
}

SpecialKind special_kind(CurveKind k) {
  return k == CurveKind::period_doubling ? SpecialKind::period_doubling
         : k == CurveKind::fold          ? SpecialKind::fold
                                         : SpecialKind::torus;
}

// At each radius, continue_in_slope from the period-1 gait `below` under the curve (in slope) finds
// the special point of the curve's kind, and Newton on the defining system at that radius, from
// the curve's interpolated point, lands on the same slope to 1e-7. With `from_slope`, the run
// starts instead from the stable gait at that slope (a fold's neighbourhood is no place for Newton).
void expect_through_one_parameter_detections(const BifurcationCurve& c, const std::vector<double>& radii, double below,
                                             std::optional<double> from_slope = std::nullopt) {
  const ModelPtr base = make_model("arc-foot");
  const CurveOptions o = radius_options();
  for (double r : radii) {
    StateVector guess;
    const double on_curve = slope_at(c, r, &guess);
    ASSERT_TRUE(std::isfinite(on_curve)) << "r " << r;
    const ModelPtr m = base->moved_along(o.direction, r - 0.3);
    StepMap map(m);
    PassiveController ctl;
    const double start = from_slope.value_or(on_curve - below);
    const auto fp = find_fixed_point(map, from_slope ? kSeedGait : guess, start, ctl);
    ASSERT_TRUE(fp.converged()) << "r " << r;
    ContinuationOptions co;
    co.slope_min = start - below, co.slope_max = on_curve + 0.02, co.max_period = 1, co.locate_tolerance = 1e-10;
    co.both_directions = false;
    const auto one = continue_in_slope(map, ctl, fp.state, start, co);
    const SpecialPoint* sp = nullptr;
    for (const auto& x : one.special)
      if (x.kind == special_kind(c.kind) && (!sp || std::abs(x.slope - on_curve) < std::abs(sp->slope - on_curve))) sp = &x;
    ASSERT_NE(sp, nullptr) << "r " << r;
    const auto corrected = correct_on_curve(base, {}, c.kind, o, r, guess, on_curve);
    ASSERT_TRUE(corrected.has_value()) << "r " << r;
    EXPECT_NEAR(corrected->slope, sp->slope, 1e-7) << "r " << r;
    EXPECT_NEAR(on_curve, sp->slope, 1e-3) << "r " << r;  // the curve's own points are that close
    EXPECT_LT(corrected->critical, 1e-8);
  }
}

TEST(BifurcationCurve, PassesThroughTheOneParameterDetectionsAtEightRadii) {
  expect_through_one_parameter_detections(pd_curve(), {0.05, 0.08, 0.12, 0.16, 0.2, 0.24, 0.28, 0.32}, 0.01);
}

// The design map from r = 0.5 (at leg length 1), where the gait loses stability by a torus and
// stops existing at a fold: both curves, run on `threads`.
DesignMap map_from_r05(int threads) {
  DesignMapOptions o;
  o.curve = radius_options();
  o.curve.param_max = 0.6;
  o.continuation.slope_min = 0.15, o.continuation.slope_max = 0.3, o.continuation.max_period = 1;
  o.continuation.locate_tolerance = 1e-10;
  o.threads = threads;
  const ModelPtr m = make_model("arc-foot")->moved_along(o.curve.direction, 0.2);
  StepMap map(m);
  PassiveController ctl;
  const auto fp = find_fixed_point(map, kSeedGait, 0.078, ctl);
  return design_map(m, {}, fp.state, 0.16, o);
}

const DesignMap& r05() {
  static const DesignMap m = map_from_r05(2);
  return m;
}

const BifurcationCurve* curve_of(const DesignMap& m, CurveKind k) {
  for (const auto& c : m.curves)
    if (c.kind == k) return &c;
  return nullptr;
}

TEST(BifurcationCurve, TorusAndFoldCurvesPassThroughTheOneParameterDetections) {
  const auto* torus = curve_of(r05(), CurveKind::torus);
  const auto* fold = curve_of(r05(), CurveKind::fold);
  ASSERT_NE(torus, nullptr);
  ASSERT_NE(fold, nullptr);
  for (const auto& p : torus->points) {
    EXPECT_LT(p.critical, 1e-8);
    int on_circle = 0;
    for (const auto& mu : p.floquet.multipliers) on_circle += std::abs(mu.imag()) > 1e-9 && std::abs(std::abs(mu) - 1.0) < 1e-8;
    EXPECT_EQ(on_circle, 2) << "slope " << p.slope << " r " << p.param;
  }
  for (const auto& p : fold->points) EXPECT_LT(p.critical, 1e-8);
  expect_through_one_parameter_detections(*torus, {0.42, 0.46, 0.5, 0.54, 0.58}, 0.01);
  expect_through_one_parameter_detections(*fold, {0.4, 0.45, 0.5, 0.55}, 0.002, 0.16);
}

// The torus curve starts at r = 0.5 and ends where its pair reaches -1, the 1:2 resonance the PD
// curve from r = 0.3 passes through too (its second multiplier reaching -1): the two locate it
// independently, to their interpolation between curve points.
TEST(BifurcationCurve, PdAndTorusCurvesMeetAtOneResonance) {
  std::vector<Codim2Point> pd_codim2;
  (void)pd_curve(&pd_codim2);
  const Codim2Point *a = nullptr, *b = nullptr;
  for (const auto& c : pd_codim2)
    if (c.kind == Codim2Kind::resonance_1_2) a = &c;
  for (const auto& c : r05().codim2)
    if (c.kind == Codim2Kind::resonance_1_2) b = &c;
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_NEAR(a->slope, b->slope, 2e-3);
  EXPECT_NEAR(a->param, b->param, 3e-3);
  EXPECT_EQ(curve_of(r05(), CurveKind::torus)->end_first.find("resonance_1_2") != std::string::npos ||
                curve_of(r05(), CurveKind::torus)->end_last.find("resonance_1_2") != std::string::npos,
            true);
}

TEST(BifurcationCurve, PdCurveTurnsBackInTheRadius) {
  std::vector<Codim2Point> c2;
  (void)pd_curve(&c2);
  int turns = 0;
  for (const auto& c : c2) turns += c.kind == Codim2Kind::parameter_turning_point && c.param > 0.39 && c.param < 0.41;
  EXPECT_EQ(turns, 1);
}

TEST(BifurcationCurve, ResultsDoNotDependOnTheThreadCount) {
  const DesignMap one = map_from_r05(1);
  const DesignMap& two = r05();
  ASSERT_EQ(one.curves.size(), two.curves.size());
  ASSERT_GE(one.curves.size(), 2u);
  for (std::size_t i = 0; i < one.curves.size(); ++i) {
    ASSERT_EQ(one.curves[i].points.size(), two.curves[i].points.size());
    EXPECT_EQ(one.curves[i].end_first, two.curves[i].end_first);
    EXPECT_EQ(one.curves[i].end_last, two.curves[i].end_last);
    for (std::size_t j = 0; j < one.curves[i].points.size(); ++j) {
      EXPECT_EQ(one.curves[i].points[j].slope, two.curves[i].points[j].slope);
      EXPECT_EQ(one.curves[i].points[j].param, two.curves[i].points[j].param);
      EXPECT_EQ(one.curves[i].points[j].state, two.curves[i].points[j].state);
    }
  }
  ASSERT_EQ(one.codim2.size(), two.codim2.size());
  for (std::size_t i = 0; i < one.codim2.size(); ++i) EXPECT_EQ(one.codim2[i].slope, two.codim2[i].slope);
}

}  // namespace
}  // namespace saunter::analysis
