// Garcia et al.'s simplest walker against the published fixed points (tests/data, from
// ../shared/reference) and the independently recomputed step times.
#include "saunter/model/simplest_walker.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/sim/step_map.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;

TEST(SimplestWalker, ReferenceCopyMatchesSharedReference) {
  const auto shared = test::shared_reference_dir() / "simplest_walker_garcia1998.csv";
  if (!std::filesystem::exists(shared)) GTEST_SKIP() << "no " << shared;
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  EXPECT_EQ(slurp(shared), slurp(test::source_dir() / "tests/data/simplest_walker_garcia1998.csv"));
}

class GarciaGaits : public ::testing::TestWithParam<IntegratorKind> {};

TEST_P(GarciaGaits, PublishedFixedPointsMapToThemselves) {
  const auto ref = test::read_csv(test::source_dir() / "tests/data/simplest_walker_garcia1998.csv");
  ASSERT_EQ(ref.rows.size(), 2u);
  auto model = std::make_shared<SimplestWalker>();
  IntegratorOptions o;
  o.kind = GetParam();
  o.rtol = 1e-12;
  o.atol = 1e-14;
  StepMap map(model, o);
  PassiveController ctl;
  for (std::size_t i = 0; i < ref.rows.size(); ++i) {
    const double gamma = ref.num(i, "gamma");
    const StateVector s = vec({ref.num(i, "theta"), ref.num(i, "theta_dot")});
    const StepResult r = map.step(s, gamma, ctl);
    ASSERT_TRUE(r.walked()) << ref.text(i, "gait") << ": " << to_string(r.reason);
    EXPECT_NEAR(r.section[0], s[0], 1e-9) << ref.text(i, "gait");
    EXPECT_NEAR(r.section[1], s[1], 1e-9) << ref.text(i, "gait");
    EXPECT_NEAR(r.duration, ref.num(i, "step_time"), 1e-8) << ref.text(i, "gait");
    // On a period-1 gait the heel strike loses what gravity gives over one step (g = m = 1).
    EXPECT_NEAR(r.energy_loss, r.step_length * std::sin(gamma), 1e-10);
    EXPECT_NEAR(r.step_length, 2 * std::sin(s[0]), 1e-8);
  }
}

INSTANTIATE_TEST_SUITE_P(BothIntegrators, GarciaGaits,
                         ::testing::Values(IntegratorKind::fast, IntegratorKind::sundials),
                         [](const auto& info) { return to_string(info.param); });

TEST(SimplestWalker, ImpactMatchesGarciaTransitionRule) {
  // Garcia eq. 4: theta+ = -theta-, dtheta+ = cos(2 theta-) dtheta-, dphi+ = cos(2 theta-)(1 - cos 2theta-) dtheta-.
  const SimplestWalker m;
  const double th = -0.21, w = -0.31;
  const StateVector pre = vec({th, -th, w, 0.17});
  const ImpactResult imp = m.impact(pre, pre, 0.01);
  const double phi_dot_post = imp.post[2] - imp.post[3];
  EXPECT_DOUBLE_EQ(imp.post[0], -th);
  EXPECT_NEAR(imp.post[2], std::cos(2 * th) * w, 1e-15);
  EXPECT_NEAR(phi_dot_post, std::cos(2 * th) * (1 - std::cos(2 * th)) * w, 1e-15);
  EXPECT_GT(imp.energy_loss, 0.0);
}

}  // namespace
}  // namespace saunter
