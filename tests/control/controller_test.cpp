// Closed loops: energy shaping about the passive gait, linear feedback placed on the linearised
// step map, policy files.
#include <cmath>
#include <fstream>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/finite_difference_jacobian.hpp"
#include "saunter/control/energy_shaping_controller.hpp"
#include "saunter/control/linear_feedback_controller.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/walk.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::vec;
namespace fs = std::filesystem;

const StateVector kGait078 = vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});

TEST(EnergyShaping, KeepsThePassiveGaitAndDrivesTheEnergyToItsReference) {
  const ModelPtr m = make_model("arc-foot");
  const double slope = 0.078;
  EnergyShapingParameters p;
  p.gain = 2.0;
  p.reference_energy = m->energy(m->section_to_state(kGait078, slope), slope);
  EnergyShapingController ctl(m, p);
  StepMap map(m);
  const analysis::FixedPoint fp = analysis::find_fixed_point(map, kGait078 + vec({1e-3, 0, 0}), slope, ctl);
  ASSERT_TRUE(fp.converged()) << fp.message;
  EXPECT_LT((fp.state - kGait078).cwiseAbs().maxCoeff(), 1e-9);
  const StepResult on_cycle = map.step(fp.state, slope, ctl);
  EXPECT_LT(on_cycle.effort, 1e-14);  // u = 0 along the gait
  // From a perturbed start: within every swing |E - E_ref| never grows (dE/dt = -k (E - E_ref) w^2,
  // the passivity argument), and over the walk the step-start energy approaches E_ref.
  class EnergyGap final : public WalkTrajectorySink {
   public:
    EnergyGap(const WalkerModel& m, double slope, double eref) : m_(m), slope_(slope), eref_(eref) {}
    void row(long step, double, const StateVector& x, SlopePoint, double) override {
      const double g = std::abs(m_.energy(x, slope_) - eref_);
      if (step == step_) worst_rise_ = std::max(worst_rise_, g - prev_);
      step_ = step, prev_ = g;
    }
    double worst_rise_ = -INFINITY;

   private:
    const WalkerModel& m_;
    double slope_, eref_, prev_ = 0;
    long step_ = -1;
  } gap_sink(*m, slope, p.reference_energy);
  WalkOptions w;
  w.steps = 15;
  w.sample_dt = 0.01;
  const WalkResult walk_res = walk(map, kGait078 + vec({0.01, 0.05, -0.1}), slope, ctl, w, &gap_sink);
  ASSERT_FALSE(walk_res.fell());
  EXPECT_LT(gap_sink.worst_rise_, 1e-9);
  auto gap = [&](const StateVector& x) { return std::abs(m->energy(x, slope) - p.reference_energy); };
  const double first = gap(walk_res.steps.front().result.start), last = gap(walk_res.steps.back().result.start);
  EXPECT_LT(last, 0.6 * first) << first << " -> " << last;
  for (std::size_t k = 1; k < walk_res.steps.size(); ++k)
    EXPECT_LT(gap(walk_res.steps[k].result.start), gap(walk_res.steps[k - 1].result.start)) << "step " << k;
}

TEST(EnergyShaping, ClosedLoopJacobianAgreesWithFiniteDifferences) {
  const ModelPtr m = make_model("arc-foot");
  EnergyShapingParameters p;
  p.gain = 3.0;
  p.reference_energy = m->energy(m->section_to_state(kGait078, 0.078), 0.078) + 0.05;
  EnergyShapingController ctl(m, p);
  IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  StepMap map(m, tight);
  const StepJacobian J = map.step_with_jacobian(kGait078, 0.078, ctl);
  analysis::FiniteDifferenceOptions fo;
  fo.step = 2e-4;  // the closed loop is strongly nonlinear: keep the h^4 term of the difference small
  const auto F = analysis::finite_difference_jacobian(map, kGait078, 0.078, ctl, fo);
  ASSERT_TRUE(J.result.walked() && F.has_value());
  EXPECT_GT(J.result.effort, 1e-6);  // the controller is acting
  EXPECT_LT((J.dP_ds - F->dP_ds).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((J.dP_dslope - F->dP_dslope).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(LinearFeedback, PolePlacementOnTheLinearisedMapStabilisesBeyondThePeriodDoubling) {
  // Passive period doubling of the arc-foot walker at 0.13988 (docs/analysis.md); at 0.15 the
  // passive period-1 gait is unstable.
  const ModelPtr m = make_model("arc-foot");
  const double slope = 0.15;
  StepMap map(m);
  PassiveController passive;
  const analysis::FixedPoint gait = analysis::find_fixed_point(map, vec({0.45, -1.75, 2.5}), slope, passive);
  ASSERT_TRUE(gait.converged()) << gait.message;
  ASSERT_FALSE(gait.floquet.stable);
  const StepJacobian J = map.step_with_jacobian(gait.state, slope, passive);
  const Eigen::Matrix3d A = J.dP_ds;
  const Eigen::Vector3d B = J.dP_du;
  // Ackermann: K = -e3' C^-1 phi(A), closed loop A + B K with the designed multipliers.
  const double p1 = 0.1, p2 = -0.2, p3 = 0.3;
  Eigen::Matrix3d C;
  C << B, A * B, A * A * B;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d phi = (A - p1 * I) * (A - p2 * I) * (A - p3 * I);
  const Eigen::RowVector3d K = -Eigen::RowVector3d(0, 0, 1) * C.inverse() * phi;
  LinearFeedbackParameters lp;
  lp.gain = K.transpose();
  lp.s_star = gait.state;
  lp.u_max = 50.0;
  const fs::path file = fs::temp_directory_path() / ("saunter_linear_" + std::to_string(::getpid()) + ".json");
  lp.save(file);
  auto ctl = analysis::make_closed_loop("linear:" + file.string(), m, {}, std::nullopt);
  fs::remove(file);
  // The measured closed-loop multipliers (step-map sensitivities through the per-step law).
  const analysis::FixedPoint cl = analysis::find_fixed_point(map, gait.state, slope, *ctl);
  ASSERT_TRUE(cl.converged());
  EXPECT_LT((cl.state - gait.state).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_TRUE(cl.floquet.stable);
  std::vector<double> got;
  for (const auto& mu : cl.floquet.multipliers) {
    EXPECT_LT(std::abs(mu.imag()), 1e-6);
    got.push_back(mu.real());
  }
  std::sort(got.begin(), got.end());
  const std::vector<double> want{p2, p1, p3};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[static_cast<std::size_t>(i)], want[static_cast<std::size_t>(i)], 1e-6);
  // And it walks back to the gait from a perturbation.
  WalkOptions w;
  w.steps = 40;
  const WalkResult wr = walk(map, gait.state + vec({0.005, 0.02, -0.02}), slope, *ctl, w);
  ASSERT_FALSE(wr.fell());
  EXPECT_LT((wr.steps.back().result.section - gait.state).cwiseAbs().maxCoeff(), 1e-8);
}

PolicyNetwork small_policy() {
  PolicyNetwork p;
  p.model = "arc-foot";
  p.inputs = {"theta1", "dtheta1", "dtheta2", "slope"};
  p.input_offset = Eigen::Vector4d(0.3, -1.5, 1.0, 0.1);
  p.input_scale = Eigen::Vector4d(5.0, 1.0, 0.5, 10.0);
  DenseLayer l1;
  l1.weights = Eigen::MatrixXd::NullaryExpr(6, 4, [](Eigen::Index i, Eigen::Index j) { return std::sin(1.0 + i + 3.0 * j); });
  l1.bias = Eigen::VectorXd::LinSpaced(6, -0.3, 0.4);
  l1.activation = Activation::tanh;
  l1.layer_norm = true;
  l1.ln_gain = Eigen::VectorXd::LinSpaced(6, 0.8, 1.2);
  l1.ln_bias = Eigen::VectorXd::LinSpaced(6, -0.1, 0.1);
  DenseLayer l2;
  l2.weights = Eigen::MatrixXd::NullaryExpr(1, 6, [](Eigen::Index, Eigen::Index j) { return 0.3 * std::cos(2.0 * j); });
  l2.bias = Eigen::VectorXd::Constant(1, 0.05);
  l2.activation = Activation::tanh;
  p.layers = {l1, l2};
  p.output_scale = 2.0;
  p.u_max = 2.0;
  p.training = {{"algo", "test"}, {"seed", 3}};
  return p;
}

TEST(PolicyFile, RoundTripsAndItsGradientIsExact) {
  const PolicyNetwork p = small_policy();
  const fs::path file = fs::temp_directory_path() / ("saunter_policy_" + std::to_string(::getpid()) + ".json");
  p.save(file);
  const PolicyNetwork q = PolicyNetwork::load(file);
  fs::remove(file);
  const Eigen::Vector4d x(0.35, -1.3, 0.9, 0.12);
  Eigen::VectorXd g;
  EXPECT_EQ(p.evaluate(x), q.evaluate(x, &g));
  EXPECT_EQ(q.training["seed"], 3);
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector4d xp = x, xm = x;
    xp[i] += 1e-6, xm[i] -= 1e-6;
    EXPECT_NEAR(g[i], (q.evaluate(xp) - q.evaluate(xm)) / 2e-6, 1e-7) << i;
  }
}

TEST(PolicyFile, MalformedFilesAreRejectedByName) {
  const fs::path dir = fs::temp_directory_path() / ("saunter_policy_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto expect_reject = [&](const std::string& name, const nlohmann::json& j, const std::string& needle) {
    std::ofstream(dir / name) << j.dump();
    try {
      PolicyNetwork::load(dir / name);
      ADD_FAILURE() << name << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  const nlohmann::json good = small_policy().to_json();
  nlohmann::json j = good;
  j["layers"][1]["weights"][0].erase(0);  // 5 columns where 6 are expected
  expect_reject("shape.json", j, "layer 1");
  j = good;
  j.erase("u_max");
  expect_reject("missing.json", j, "u_max");
  j = good;
  j["layers"][0]["bias"][2] = nullptr;  // what a NaN becomes when dumped
  expect_reject("nan.json", j, "numbers");
  j = good;
  j["format"] = "other";
  expect_reject("format.json", j, "format");
  std::ofstream(dir / "literal_nan.json") << "{\"format\": \"saunter-policy\", \"u_max\": NaN}";
  EXPECT_THROW(PolicyNetwork::load(dir / "literal_nan.json"), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(PolicyController, PerStepChainRuleMatchesFiniteDifferences) {
  const ModelPtr m = make_model("arc-foot");
  auto net = std::make_shared<const PolicyNetwork>(small_policy());
  PolicyController ctl(net, m->section_names());
  IntegratorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  StepMap map(m, tight);
  const StepJacobian J = map.step_with_jacobian(kGait078, 0.078, ctl);
  analysis::FiniteDifferenceOptions fo;
  fo.step = 2e-4;  // the policy's slope input is scaled by 10: keep the h^4 term small
  const auto F = analysis::finite_difference_jacobian(map, kGait078, 0.078, ctl, fo);
  ASSERT_TRUE(J.result.walked() && F.has_value());
  EXPECT_LT((J.dP_ds - F->dP_ds).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((J.dP_dslope - F->dP_dslope).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(MakeController, SpecsAndErrors) {
  // The grammar is the analysis layer's (the core has the controllers, no parser).
  const ModelPtr m = make_model("arc-foot");
  const auto make = [&](const std::string& spec, const ModelPtr& model) {
    return analysis::make_closed_loop(spec, model, {}, std::nullopt);
  };
  EXPECT_EQ(make("passive", m)->name(), "passive");
  EXPECT_NO_THROW(make("energy:k=2,eref=30,umax=5", m));
  EXPECT_THROW(make("energy:k=2,ref=0.05,eref=30", m), std::invalid_argument);
  EXPECT_THROW(make("energy:k=2,eref=1,foo=3", m), std::invalid_argument);
  EXPECT_THROW(make("linear:/nonexistent.json", m), std::invalid_argument);
  EXPECT_THROW(make("policy:/nonexistent.json", m), std::invalid_argument);
  EXPECT_THROW(make("pid:1", m), std::invalid_argument);
  EXPECT_THROW(make("energy:k=1,eref=1", make_model("simplest")), std::invalid_argument);
  try {
    make("pid:1", m);
    ADD_FAILURE() << "pid:1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(analysis::controller_forms()), std::string::npos) << e.what();
  }
  // The analysis layer resolves a reference slope to the passive gait's energy.
  const auto ref = analysis::make_closed_loop("energy:k=2,ref=0.078", m, {}, std::nullopt);
  const double eref = ref->describe()["eref"].get<double>();
  EXPECT_NEAR(eref, m->energy(m->section_to_state(kGait078, 0.078), 0.078), 1e-8);
  // Without a slope (a job spanning slopes) energy-best is scheduled; a reference slope makes no
  // sense there. (A narrow range: the whole range's tuning is EnergyBaseline's, and takes a minute
  // under ASan.)
  const auto sched = analysis::make_closed_loop("energy-best:from=0.07,to=0.09", m, {}, std::nullopt);
  EXPECT_EQ(sched->describe()["k"], "scheduled");
  EXPECT_THROW(analysis::make_closed_loop("energy-best:ref=0.1", m, {}, std::nullopt), std::invalid_argument);
}

// check_closed_loop refuses what make_closed_loop refuses, with the same OptionError, and accepts
// the rest without building them (the gait searches and tunings are the makers' seconds of work).
TEST(MakeController, TheCheckRefusesWhatTheMakerRefuses) {
  const ModelPtr m = make_model("arc-foot");
  const auto refusal = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const OptionError& e) {
      return e.field() + ": " + e.what();
    }
    return std::string("accepted");
  };
  // (the pair by name, not a structured binding: clang 14 cannot capture one in a lambda)
  for (const auto& c : std::vector<std::pair<std::string, std::optional<double>>>{
           {"passive", 0.078}, {"torque:0.2", 0.078}, {"energy:k=2,eref=30", std::nullopt}, {"pid:1", 0.078},
           {"torque:x", 0.078}, {"energy:k=2,ref=0.05,eref=30", 0.078}, {"energy:k=2,bogus=1", std::nullopt},
           {"energy:ref=0.078", 0.078}, {"energy-best:from=0.1", 0.078}, {"energy-best:ref=0.1", std::nullopt},
           {"linear:/nonexistent.json", 0.078}, {"policy:/nonexistent.json", 0.078}}) {
    const std::string& spec = c.first;
    const std::optional<double> slope = c.second;
    const std::string made = refusal([&] { analysis::make_closed_loop(spec, m, {}, slope); });
    EXPECT_EQ(refusal([&] { analysis::check_closed_loop(spec, m, slope); }), made) << spec;
  }
  const ModelPtr simplest = make_model("simplest");
  for (const std::string spec : {"energy:k=1,eref=1", "energy:k=1", "energy:k=1,ref=0.01", "energy-best", "torque:1"})
    EXPECT_EQ(refusal([&] { analysis::check_closed_loop(spec, simplest, 0.01); }),
              refusal([&] { analysis::make_closed_loop(spec, simplest, {}, 0.01); }))
        << spec;
  // The forms that search for a gait or tune a gain first, accepted by the check alone.
  for (const std::string spec : {"energy:k=2", "energy:k=2,ref=0.078", "energy-best", "energy-best:kmax=5"}) {
    EXPECT_EQ(refusal([&] { analysis::check_closed_loop(spec, m, 0.078); }), "accepted") << spec;
    EXPECT_EQ(refusal([&] { analysis::check_closed_loop(spec, m, std::nullopt); }), "accepted") << spec;
  }
}

TEST(EnergyBest, TunedGainIsNoWorseThanPassiveOrAFixedGain) {
  const ModelPtr m = make_model("arc-foot");
  const double slope = 0.15;  // passive period-1 is unstable here
  analysis::EnergyTuningOptions o;
  const analysis::EnergyTuning t = analysis::tune_energy_shaping(m, slope, {}, o);
  ASSERT_TRUE(t.found) << t.message;
  StepMap map(m);
  PassiveController passive;
  const auto passive_fp = analysis::find_fixed_point(map, t.gait.state, slope, passive);
  ASSERT_TRUE(passive_fp.converged());
  EXPECT_LE(t.gait.floquet.spectral_radius, passive_fp.floquet.spectral_radius + 1e-12);
  EnergyShapingParameters fixed = t.parameters;
  fixed.gain = 1.0;
  EnergyShapingController fixed_ctl(m, fixed);
  const auto fp1 = analysis::find_fixed_point(map, t.gait.state, slope, fixed_ctl);
  if (fp1.converged()) {
    EXPECT_LE(t.gait.floquet.spectral_radius, fp1.floquet.spectral_radius + 1e-9);
  }
}

}  // namespace
}  // namespace saunter
