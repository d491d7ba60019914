// The policy shipped in data/policies/ (docs/learning.md): it loads as a controller for the arc-foot
// walker, converges from both Table 3 states (where the passive walker falls), and on a reduced
// evaluation set it succeeds everywhere, as the full set recorded in its training field says.
#include <gtest/gtest.h>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/fixed_point.hpp"
#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/control/policy_network.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/learn/walking_env.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

const std::string kPolicy = (test::source_dir() / "data/policies/arc-foot-ddpg-per.json").string();

TEST(ShippedPolicy, RecordsHowItWasTrained) {
  const PolicyNetwork p = PolicyNetwork::load(kPolicy);
  EXPECT_EQ(p.model, "arc-foot");
  ASSERT_TRUE(p.training.contains("command"));
  EXPECT_NE(p.training["command"].get<std::string>().find("train"), std::string::npos);
  EXPECT_EQ(p.training["seed"].get<int>(), 2);  // data/policies/README.md says why 2
  EXPECT_GE(p.training["evaluation"]["success_rate"].get<double>(), 0.95);
}

TEST(ShippedPolicy, ConvergesFromBothTable3StatesAndOnAReducedSet) {
  const ModelPtr model = make_model("arc-foot");
  const auto ctl = analysis::make_closed_loop("policy:" + kPolicy, model, learn::learning_integrator_options(), {});
  analysis::EvaluationSetOptions o;
  o.slopes = 5;
  o.per_slope = 2;
  o.seed = 7;  // not the training evaluation set's seed
  const auto set = analysis::build_evaluation_set(model, learn::learning_integrator_options(), o);
  const auto report = analysis::evaluate(set, *ctl, model, learn::learning_integrator_options(), 2);
  ASSERT_EQ(report.summary.table3.size(), 2u);
  for (const auto& t : report.summary.table3) EXPECT_EQ(t.outcome, "converged") << "Table 3 " << t.label;
  EXPECT_EQ(report.summary.successes, report.summary.cases);
}

TEST(ShippedPolicy, ItsClosedLoopGaitAt015IsStableBeyondThePassiveDoubling) {
  // Passive period-1 gaits are unstable above 0.1399; the policy's closed loop has a stable one.
  const ModelPtr model = make_model("arc-foot");
  const IntegratorOptions iopt;
  const auto ctl = analysis::make_closed_loop("policy:" + kPolicy, model, iopt, 0.15);
  StepMap map(model, iopt);
  const auto passive = analysis::passive_gait(model, 0.15, iopt);
  ASSERT_TRUE(passive && passive->converged());
  EXPECT_GT(passive->floquet.spectral_radius, 1.0);
  const auto fp = analysis::find_fixed_point(map, passive->state, 0.15, *ctl);
  ASSERT_TRUE(fp.converged()) << fp.message;
  EXPECT_LT(fp.floquet.spectral_radius, 1.0);
}

}  // namespace
}  // namespace saunter
