// Sensitivity-based Jacobians of the step map against published multipliers, an analytic one, and
// Richardson-extrapolated finite differences.
#include <cmath>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "saunter/analysis/finite_difference_jacobian.hpp"
#include "saunter/control/constant_torque_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;

TEST(StepJacobian, SimplestWalkerMultipliersMatchTheReference) {
  const auto ref = test::read_csv(test::source_dir() / "tests/data/simplest_walker_garcia1998.csv");
  StepMap map(make_model("simplest"));
  PassiveController ctl;
  for (std::size_t i = 0; i < ref.rows.size(); ++i) {
    const StepJacobian J = map.step_with_jacobian(vec({ref.num(i, "theta"), ref.num(i, "theta_dot")}),
                                                  ref.num(i, "gamma"), ctl);
    ASSERT_TRUE(J.result.walked());
    Eigen::Matrix2d A = J.dP_ds;
    Eigen::EigenSolver<Eigen::Matrix2d> es(A);
    auto ev = es.eigenvalues();
    // Order as in the file: larger real part first, then positive imaginary part first.
    if (ev[0].real() < ev[1].real() || (ev[0].real() == ev[1].real() && ev[0].imag() < ev[1].imag()))
      std::swap(ev[0], ev[1]);
    if (std::abs(ev[0].imag()) > 0 && ev[0].imag() < 0) std::swap(ev[0], ev[1]);
    const double tol = ref.num(i, "eig_tolerance");
    EXPECT_NEAR(ev[0].real(), ref.num(i, "eig1_re"), tol) << ref.text(i, "gait");
    EXPECT_NEAR(ev[0].imag(), ref.num(i, "eig1_im"), tol) << ref.text(i, "gait");
    EXPECT_NEAR(ev[1].real(), ref.num(i, "eig2_re"), tol) << ref.text(i, "gait");
    EXPECT_NEAR(ev[1].imag(), ref.num(i, "eig2_im"), tol) << ref.text(i, "gait");
    EXPECT_NEAR(J.result.duration, ref.num(i, "step_time"), 1e-8);
  }
}

TEST(StepJacobian, RimlessWheelMultiplierIsCosSquaredTwoAlpha) {
  auto m = std::make_shared<RimlessWheel>(RimlessWheelParameters{});
  StepMap map(m);
  PassiveController ctl;
  const double slope = 0.1;
  const StepJacobian J = map.step_with_jacobian(vec({m->analytic_omega(slope)}), slope, ctl);
  ASSERT_TRUE(J.result.walked());
  EXPECT_NEAR(J.dP_ds(0, 0), m->analytic_multiplier(), 1e-10);
}

TEST(StepJacobian, ArcFootAgreesWithRichardsonFiniteDifferences) {
  IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  StepMap map(make_model("arc-foot"), tight);
  for (double u : {0.0, 0.3}) {
    ConstantTorqueController ctl(u);
    const StateVector s = vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});
    const StepJacobian J = map.step_with_jacobian(s, 0.078, ctl);
    analysis::FiniteDifferenceOptions fo;
    fo.step = 1e-3;
    const auto F = analysis::finite_difference_jacobian(map, s, 0.078, ctl, fo);
    ASSERT_TRUE(J.result.walked());
    ASSERT_TRUE(F.has_value());
    EXPECT_LT((J.dP_ds - F->dP_ds).cwiseAbs().maxCoeff(), 1e-7) << "u " << u << "\n" << J.dP_ds << "\n\n" << F->dP_ds;
    EXPECT_LT((J.dP_du - F->dP_du).cwiseAbs().maxCoeff(), 1e-7) << "u " << u;
    EXPECT_LT((J.dP_dslope - F->dP_dslope).cwiseAbs().maxCoeff(), 1e-7) << "u " << u;
    EXPECT_LT((J.dT_ds - F->dT_ds).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_NEAR(J.dT_du, F->dT_du, 1e-7);
    EXPECT_NEAR(J.dT_dslope, F->dT_dslope, 1e-7);
  }
}

}  // namespace
}  // namespace saunter
