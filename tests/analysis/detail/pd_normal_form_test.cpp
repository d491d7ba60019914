// The PD normal-form coefficient on maps whose coefficient is known in closed form: a fixed point
// at the origin with multipliers -1 and lambda, in coordinates mixed by a linear map T so that the
// eigenvectors are neither unit nor orthogonal.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include <Eigen/LU>

#include "../../../analysis/src/detail/pd_normal_form.hpp"

namespace saunter::analysis::detail {
namespace {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

// g(x, y) = (-x + b x^2 + c x^3 + x y + e x^5, lambda y + a x^2). Its centre manifold is
// y = a x^2 / (1 - lambda) + O(x^3), on which x -> -x + b x^2 + (c + a / (1 - lambda)) x^3, so the
// coefficient is c + a / (1 - lambda) + b^2 in x (e x^5 is beyond the cubic order: it only makes
// the central differences inexact). In u = T (x, y) the critical vector is T e_x, and measured along
// the unit vector the coefficient scales with 1 / |T e_x|^2.
struct Mixed {
  double a, b, c, e, lambda;
  Mat T;
  double expected() const { return (c + a / (1 - lambda) + b * b) / T.col(0).squaredNorm(); }
  Mat jacobian(const Vec& u) const {
    const Vec xy = T.fullPivLu().solve(u);
    const double x = xy[0], y = xy[1];
    Mat Jg(2, 2);
    Jg << -1 + 2 * b * x + 3 * c * x * x + y + 5 * e * std::pow(x, 4), x, 2 * a * x, lambda;
    return T * Jg * T.inverse();
  }
  JacobianAt at() const {
    return [this](const Vec& u) { return std::optional<Mat>(jacobian(u)); };
  }
};

Mixed example(double a, double b, double c, double lambda) {
  Mixed m{a, b, c, 0.7, lambda, Mat(2, 2)};
  m.T << 1.3, 0.4, -0.6, 0.9;
  return m;
}

TEST(PdNormalForm, MatchesTheCentreManifoldCoefficient) {
  for (const auto& m : {example(0.5, 0.3, -0.2, 0.4), example(-1.5, 0.8, 0.1, -0.6), example(2.0, -0.4, -3.0, 0.9)}) {
    const Vec x0 = Vec::Zero(2);
    const auto nf = pd_normal_form(m.jacobian(x0), x0, m.at(), 1e-3);
    ASSERT_TRUE(nf.has_value());
    // The x^5 term leaves an O(h^2) difference error, a few 1e-6 relative at h = 1e-3.
    EXPECT_NEAR(nf->c, m.expected(), 2e-5 * std::abs(m.expected()));
    EXPECT_NEAR(nf->q.norm(), 1.0, 1e-12);
    EXPECT_NEAR(nf->p.dot(nf->q), 1.0, 1e-12);
    EXPECT_LT((m.jacobian(x0) * nf->q + nf->q).norm(), 1e-12);
  }
}

TEST(PdNormalForm, TheSignSaysTheCriticality) {
  // c + a / (1 - lambda) + b^2 of either sign.
  const Vec x0 = Vec::Zero(2);
  const auto super = example(0.5, 0.3, 0.1, 0.4), sub = example(-1.0, 0.3, -0.5, 0.4);
  ASSERT_GT(super.expected(), 0);
  ASSERT_LT(sub.expected(), 0);
  EXPECT_GT(pd_normal_form(super.jacobian(x0), x0, super.at(), 1e-3)->c, 0);
  EXPECT_LT(pd_normal_form(sub.jacobian(x0), x0, sub.at(), 1e-3)->c, 0);
}

TEST(PdNormalForm, DifferenceErrorFallsWithTheSquareOfTheStep) {
  const auto m = example(0.5, 0.3, -0.2, 0.4);
  const Vec x0 = Vec::Zero(2);
  const double e1 = pd_normal_form(m.jacobian(x0), x0, m.at(), 0.04)->c - m.expected();
  const double e2 = pd_normal_form(m.jacobian(x0), x0, m.at(), 0.02)->c - m.expected();
  ASSERT_GT(std::abs(e1), 1e-8);  // the x^5 term makes the differences inexact
  EXPECT_NEAR(e1 / e2, 4.0, 0.1);
}

TEST(PdNormalForm, UndefinedAtAFoldFlipAResonanceOrWithoutARealMinusOne) {
  const Vec x0 = Vec::Zero(2);
  // lambda = 1: I - J is singular (fold-flip).
  const auto ff = example(0.5, 0.3, -0.2, 1.0);
  EXPECT_FALSE(pd_normal_form(ff.jacobian(x0), x0, ff.at(), 1e-3).has_value());
  // A Jordan block at -1 (1:2 resonance): left and right eigenvectors are orthogonal.
  Mat jordan(2, 2);
  jordan << -1, 1, 0, -1;
  const JacobianAt same = [&](const Vec&) { return std::optional<Mat>(jordan); };
  EXPECT_FALSE(pd_normal_form(jordan, x0, same, 1e-3).has_value());
  // The multipliers nearest -1 are a complex pair.
  Mat rot(2, 2);
  rot << -0.9, 0.3, -0.3, -0.9;
  const JacobianAt rot_at = [&](const Vec&) { return std::optional<Mat>(rot); };
  EXPECT_FALSE(pd_normal_form(rot, x0, rot_at, 1e-3).has_value());
  // The map is not defined beside the point (the walker fell there).
  const auto m = example(0.5, 0.3, -0.2, 0.4);
  const JacobianAt none = [](const Vec&) { return std::optional<Mat>(); };
  EXPECT_FALSE(pd_normal_form(m.jacobian(x0), x0, none, 1e-3).has_value());
}

}  // namespace
}  // namespace saunter::analysis::detail
