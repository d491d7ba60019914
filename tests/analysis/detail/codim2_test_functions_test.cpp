// The codim-2 detections of a bifurcation curve on multipliers whose crossings are known: one
// multiplier (or pair) moves linearly between two curve points, so each test function's zero, and
// the interpolated location, are exact.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "../../../analysis/src/detail/codim2_test_functions.hpp"

namespace saunter::analysis::detail {
namespace {

using C = std::complex<double>;
using Mu = std::vector<C>;

C polar(double r, double deg) { return std::polar(r, deg * std::numbers::pi / 180.0); }

std::vector<Codim2Kind> kinds(const std::vector<Codim2Crossing>& v) {
  std::vector<Codim2Kind> k;
  for (const auto& c : v) k.push_back(c.kind);
  return k;
}

TEST(Codim2TestFunctions, CriticalMultipliersAreTheOnesNearestTheCondition) {
  EXPECT_EQ(critical_multipliers(CurveKind::period_doubling, {C(0.5), C(-0.99), C(-1.2)}), std::vector<std::size_t>{1});
  EXPECT_EQ(critical_multipliers(CurveKind::fold, {C(-1.0), C(0.3), C(1.01)}), std::vector<std::size_t>{2});
  // A torus takes the complex pair whose product is nearest 1, never a real pair.
  EXPECT_EQ(critical_multipliers(CurveKind::torus, {C(0.5), polar(1.0, 40), polar(1.0, -40), C(2.0)}),
            (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(critical_multipliers(CurveKind::torus,
                                 {polar(0.5, 70), polar(0.5, -70), polar(1.001, 20), polar(1.001, -20)}),
            (std::vector<std::size_t>{2, 3}));
  EXPECT_TRUE(critical_multipliers(CurveKind::torus, {C(0.5), C(2.0), C(-1.0)}).empty());
}

TEST(Codim2TestFunctions, CriticalDistanceMeasuresTheCondition) {
  EXPECT_NEAR(critical_distance(CurveKind::period_doubling, {C(0.2), C(-1.0 + 3e-9)}), 3e-9, 1e-15);
  EXPECT_NEAR(critical_distance(CurveKind::fold, {C(1.0 - 2e-9), C(0.4)}), 2e-9, 1e-15);
  EXPECT_NEAR(critical_distance(CurveKind::torus, {polar(1.0 + 5e-9, 30), polar(1.0 + 5e-9, -30), C(0.1)}), 5e-9,
              1e-14);
  EXPECT_TRUE(std::isinf(critical_distance(CurveKind::torus, {C(0.5), C(2.0)})));
}

TEST(Codim2TestFunctions, AnotherMultiplierThroughMinusOneOnAPdCurveIsA12Resonance) {
  // -1 is critical; the other goes -0.8 -> -1.4: it passes -1 a third of the way.
  const auto c = codim2_crossings(CurveKind::period_doubling, {C(-1.0), C(-0.8)}, {C(-1.0), C(-1.4)});
  ASSERT_EQ(kinds(c), std::vector<Codim2Kind>{Codim2Kind::resonance_1_2});
  EXPECT_NEAR(c[0].alpha, 1.0 / 3.0, 1e-12);
}

TEST(Codim2TestFunctions, PlusOneMeetingMinusOneIsAFoldFlipOnBothCurves) {
  const auto pd = codim2_crossings(CurveKind::period_doubling, {C(-1.0), C(0.9)}, {C(-1.0), C(1.3)});
  ASSERT_EQ(kinds(pd), std::vector<Codim2Kind>{Codim2Kind::fold_flip});
  EXPECT_NEAR(pd[0].alpha, 0.25, 1e-12);
  const auto fold = codim2_crossings(CurveKind::fold, {C(-0.5), C(1.0)}, {C(-1.5), C(1.0)});
  ASSERT_EQ(kinds(fold), std::vector<Codim2Kind>{Codim2Kind::fold_flip});
  EXPECT_NEAR(fold[0].alpha, 0.5, 1e-12);
}

TEST(Codim2TestFunctions, AnotherMultiplierThroughPlusOneOnAFoldCurveIsA11Resonance) {
  const auto c = codim2_crossings(CurveKind::fold, {C(1.0), C(0.8)}, {C(1.0), C(1.2)});
  ASSERT_EQ(kinds(c), std::vector<Codim2Kind>{Codim2Kind::resonance_1_1});
  EXPECT_NEAR(c[0].alpha, 0.5, 1e-12);
}

TEST(Codim2TestFunctions, AComplexPairThroughTheCircleMeetsATorusCurve) {
  // A pair of modulus 0.9 -> 1.3 beside the PD multiplier: a PD curve meets a torus curve at 1/4.
  const Mu a{C(-1.0), polar(0.9, 50), polar(0.9, -50)}, b{C(-1.0), polar(1.3, 55), polar(1.3, -55)};
  const auto pd = codim2_crossings(CurveKind::period_doubling, a, b);
  ASSERT_EQ(kinds(pd), std::vector<Codim2Kind>{Codim2Kind::pd_torus});
  EXPECT_NEAR(pd[0].alpha, 0.25, 1e-12);
  // The same beside a fold multiplier: fold-torus.
  const auto fold = codim2_crossings(CurveKind::fold, {C(1.0), polar(1.1, 50), polar(1.1, -50)},
                                     {C(1.0), polar(0.7, 50), polar(0.7, -50)});
  ASSERT_EQ(kinds(fold), std::vector<Codim2Kind>{Codim2Kind::fold_torus});
  EXPECT_NEAR(fold[0].alpha, 0.25, 1e-12);
}

TEST(Codim2TestFunctions, ARealMultiplierThroughMinusOrPlusOneOnATorusCurve) {
  // The torus pair stays on the circle; a real third multiplier passes -1 (PD-torus) or +1.
  const auto pd = codim2_crossings(CurveKind::torus, {polar(1.0, 80), polar(1.0, -80), C(-0.6)},
                                   {polar(1.0, 82), polar(1.0, -82), C(-1.4)});
  ASSERT_EQ(kinds(pd), std::vector<Codim2Kind>{Codim2Kind::pd_torus});
  EXPECT_NEAR(pd[0].alpha, 0.5, 1e-12);
  const auto fold = codim2_crossings(CurveKind::torus, {polar(1.0, 80), polar(1.0, -80), C(1.1)},
                                     {polar(1.0, 82), polar(1.0, -82), C(0.7)});
  ASSERT_EQ(kinds(fold), std::vector<Codim2Kind>{Codim2Kind::fold_torus});
  EXPECT_NEAR(fold[0].alpha, 0.25, 1e-12);
}

TEST(Codim2TestFunctions, NothingIsFoundWhereNoTestFunctionChangesSign) {
  // Others that move without crossing, multipliers that come and go in conjugate pairs, and a
  // curve whose only other multiplier is the torus pair itself.
  EXPECT_TRUE(codim2_crossings(CurveKind::period_doubling, {C(-1.0), C(0.2)}, {C(-1.0), C(0.7)}).empty());
  EXPECT_TRUE(codim2_crossings(CurveKind::fold, {C(1.0), polar(0.5, 30), polar(0.5, -30)},
                               {C(1.0), polar(0.9, 60), polar(0.9, -60)})
                  .empty());
  EXPECT_TRUE(codim2_crossings(CurveKind::torus, {polar(1.0, 40), polar(1.0, -40)}, {polar(1.0, 45), polar(1.0, -45)})
                  .empty());
  // A real other multiplier that becomes complex has no finite test function on both sides.
  EXPECT_TRUE(codim2_crossings(CurveKind::period_doubling, {C(-1.0), C(0.5), C(0.6)},
                               {C(-1.0), polar(0.55, 5), polar(0.55, -5)})
                  .empty());
}

TEST(Codim2TestFunctions, TwoCrossingsInOneStepAreBothReported) {
  // Beside the PD multiplier, one other passes +1 and another -1 in the same step.
  const auto c = codim2_crossings(CurveKind::period_doubling, {C(-1.0), C(0.9), C(-0.9)}, {C(-1.0), C(1.1), C(-1.1)});
  EXPECT_EQ(kinds(c), (std::vector<Codim2Kind>{Codim2Kind::fold_flip, Codim2Kind::resonance_1_2}));
}

TEST(Codim2TestFunctions, ATorusPairTurnsRealAtPlusOneOrMinusOne) {
  EXPECT_EQ(torus_pair_end({polar(1.0, 3), polar(1.0, -3), C(0.2)}), Codim2Kind::resonance_1_1);
  EXPECT_EQ(torus_pair_end({polar(1.0, 177), polar(1.0, -177), C(0.2)}), Codim2Kind::resonance_1_2);
  EXPECT_EQ(torus_pair_end({polar(1.0, 60), polar(1.0, -60), C(0.2)}), Codim2Kind::neutral_saddle);
}

TEST(Codim2TestFunctions, ANormalFormCoefficientThroughZeroIsAGeneralisedPeriodDoubling) {
  const Mu mu{C(-1.0), C(0.4), C(-0.05)};
  // c from 0.3 to -0.1: zero three quarters of the way; either direction.
  const auto g = generalized_pd_crossing(mu, mu, 0.3, -0.1);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->kind, Codim2Kind::generalized_period_doubling);
  EXPECT_NEAR(g->alpha, 0.75, 1e-12);
  EXPECT_NEAR(generalized_pd_crossing(mu, mu, -0.2, 0.2)->alpha, 0.5, 1e-12);
  // No sign change, or the coefficient undefined at an end: nothing.
  EXPECT_FALSE(generalized_pd_crossing(mu, mu, 0.3, 0.1).has_value());
  EXPECT_FALSE(generalized_pd_crossing(mu, mu, -0.3, -0.1).has_value());
  EXPECT_FALSE(generalized_pd_crossing(mu, mu, NAN, -0.1).has_value());
  EXPECT_FALSE(generalized_pd_crossing(mu, mu, 0.3, NAN).has_value());
}

TEST(Codim2TestFunctions, ASignChangeThroughTheResonancePoleIsNoGeneralisedPeriodDoubling) {
  // A second multiplier crosses -1 (1:2 resonance): c passes through its pole, as the walker's does.
  EXPECT_FALSE(generalized_pd_crossing({C(-1.0), C(-0.9)}, {C(-1.0), C(-1.1)}, 1.29, -5.97).has_value());
  // A second multiplier crosses +1 (fold-flip): I - J is singular there.
  EXPECT_FALSE(generalized_pd_crossing({C(-1.0), C(0.95)}, {C(-1.0), C(1.05)}, 2.0, -3.0).has_value());
  // The same sign change with the other multiplier staying clear of -1 and +1 is one.
  EXPECT_TRUE(generalized_pd_crossing({C(-1.0), C(-0.7)}, {C(-1.0), C(-0.8)}, 1.29, -5.97).has_value());
}

}  // namespace
}  // namespace saunter::analysis::detail
