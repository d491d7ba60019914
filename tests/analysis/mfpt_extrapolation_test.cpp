// Richardson extrapolation of a chain's MFPT over the mesh: exact on sequences that follow the
// assumed law, the observed order of sequences that follow another, and the undefined cases.
// Its accuracy on real chains is checked against Monte Carlo walks in
// tests/app/metastability_job_test.cpp (MethodAgreement).
#include "saunter/analysis/mfpt_extrapolation.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter::analysis {
namespace {

// ln T(h) = ln T0 + c h^p.
double law(double t0, double c, double p, double h) { return t0 * std::exp(c * std::pow(h, p)); }

TEST(MfptExtrapolation, IsExactOnTheSecondOrderLawItAssumes) {
  for (double c : {-3.0, -0.4, 0.7}) {
    const double h = 0.2, t0 = 812.5;
    const MfptExtrapolation e = extrapolate_mfpt(law(t0, c, 2, h), law(t0, c, 2, h / 2), 2.0);
    EXPECT_NEAR(e.mfpt / t0, 1.0, 1e-13) << c;
    // The band is 1.25 times the correction: |c| (h/2)^2 in ln T.
    EXPECT_NEAR(e.log_error, 1.25 * std::abs(c) * 0.01, 1e-13) << c;
    // Another ratio (a lattice of 48 refined to 96 is 2; 32 to 96 is 3).
    const MfptExtrapolation e3 = extrapolate_mfpt(law(t0, c, 2, h), law(t0, c, 2, h / 3), 3.0);
    EXPECT_NEAR(e3.mfpt / t0, 1.0, 1e-13) << c;
  }
}

TEST(MfptExtrapolation, ItsErrorOnAThirdOrderTermShrinksByEightPerHalving) {
  // ln T = ln T0 + h^2 + h^3: after extrapolation the h^3 term is left, so halving h divides the
  // error of ln T by about 8, against 4 for the finest mesh alone.
  auto t = [](double h) { return 100.0 * std::exp(h * h + h * h * h); };
  double previous = 0.0;
  for (double h : {0.4, 0.2, 0.1, 0.05}) {
    const double err = std::abs(std::log(extrapolate_mfpt(t(h), t(h / 2), 2.0).mfpt / 100.0));
    const double raw = std::abs(std::log(t(h / 2) / 100.0));
    EXPECT_LT(err, raw / 3) << h;
    if (previous > 0) {
      EXPECT_NEAR(previous / err, 8.0, 1.5) << h;
    }
    previous = err;
  }
}

TEST(MfptExtrapolation, ObservedOrderRecoversTheLawsOrder) {
  for (double p : {1.0, 2.0, 2.7}) {
    const double h = 0.3;
    EXPECT_NEAR(observed_mesh_order(law(50, -1.3, p, h), law(50, -1.3, p, h / 2), law(50, -1.3, p, h / 4), 2.0), p, 1e-9)
        << p;
  }
  // Changes of opposite signs (an oscillating sequence) or none have no order.
  EXPECT_TRUE(std::isnan(observed_mesh_order(70, 75, 72, 2.0)));
  EXPECT_TRUE(std::isnan(observed_mesh_order(70, 70, 72, 2.0)));
}

TEST(MfptExtrapolation, UndefinedInputsGiveNoFigureAndBadParametersThrow) {
  EXPECT_TRUE(std::isnan(extrapolate_mfpt(INFINITY, 40, 2.0).mfpt));
  EXPECT_TRUE(std::isnan(extrapolate_mfpt(30, NAN, 2.0).mfpt));
  EXPECT_TRUE(std::isnan(extrapolate_mfpt(0.5, 40, 2.0).mfpt));  // an MFPT below one step is no MFPT
  // A sequence falling towards one step is held there: no walk is shorter.
  EXPECT_EQ(extrapolate_mfpt(2.0, 1.01, 2.0).mfpt, 1.0);
  EXPECT_THROW(extrapolate_mfpt(30, 40, 1.0), std::invalid_argument);
  EXPECT_THROW(extrapolate_mfpt(30, 40, 2.0, 0.0), std::invalid_argument);
  EXPECT_THROW(extrapolate_mfpt(30, 40, 2.0, 2.0, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::analysis
