// saunter evaluate end to end: the passive walker and a policy on a reduced set, bad input.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "saunter/control/policy_network.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using test::Cli;
using test::CliRun;
using test::slurp;

const char* kSmallSet = "--slopes 2 --slope-min 0.06 --slope-max 0.1 --per-slope 2 --steps 30 --window 5";

// A policy whose output is identically zero: it must evaluate exactly like the passive walker.
PolicyNetwork zero_policy(const std::string& model = "arc-foot") {
  PolicyNetwork p;
  p.model = model;
  p.inputs = {"theta1", "dtheta1", "dtheta2", "slope"};
  p.input_offset = Eigen::Vector4d(0.35, -1.5, 1.5, 0.09);
  p.input_scale = Eigen::Vector4d(10.0, 2.0, 1.0, 14.0);
  DenseLayer l1;
  l1.weights = Eigen::MatrixXd::Constant(4, 4, 0.1);
  l1.bias = Eigen::VectorXd::Zero(4);
  l1.activation = Activation::relu;
  DenseLayer l2;
  l2.weights = Eigen::MatrixXd::Zero(1, 4);
  l2.bias = Eigen::VectorXd::Zero(1);
  l2.activation = Activation::tanh;
  p.layers = {l1, l2};
  p.output_scale = 1.0;
  p.u_max = 1.0;
  return p;
}

TEST_F(Cli, EvaluatePassiveWritesCasesMetaAndSummary) {
  const CliRun r = run(std::string("evaluate --controller passive ") + kSmallSet + " --json --out e.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controller"], "passive");
  EXPECT_EQ(j["summary"]["cases"], 6);
  ASSERT_EQ(j["summary"]["table3"].size(), 2u);
  EXPECT_EQ(j["summary"]["table3"][0]["label"], "a");
  EXPECT_EQ(j["summary"]["table3"][0]["outcome"], "hip_too_low");  // docs/model.md
  EXPECT_EQ(j["summary"]["per_slope"].size(), 2u);
  const auto csv = test::read_csv(dir_ / "e.csv");
  ASSERT_EQ(csv.rows.size(), 6u);
  EXPECT_EQ(csv.text(0, "label"), "a");
  EXPECT_EQ(csv.text(0, "outcome"), "hip_too_low");
  EXPECT_EQ(csv.num(0, "steps_walked"), 3);
  const auto meta = nlohmann::json::parse(slurp(dir_ / "e.meta.json"));
  EXPECT_EQ(meta["command"], "evaluate");
  EXPECT_EQ(meta["seed"], 1);
  EXPECT_EQ(meta["evaluation_set"]["per_slope"], 2);

  // The text summary names the success rate and both Table 3 states.
  const CliRun t = run(std::string("evaluate --controller passive ") + kSmallSet + " --out e2.csv");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("success "), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("Table 3 a (slope 0.078): fell at step 4 (hip_too_low)"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("Table 3 b"), std::string::npos) << t.out;
}

TEST_F(Cli, EvaluateAZeroPolicyMatchesThePassiveWalker) {
  zero_policy().save(dir_ / "zero.json");
  const CliRun p = run(std::string("evaluate zero.json ") + kSmallSet + " --json --out p.csv");
  ASSERT_EQ(p.code, 0) << p.err;
  const CliRun q = run(std::string("evaluate --controller passive ") + kSmallSet + " --json --out q.csv");
  ASSERT_EQ(q.code, 0) << q.err;
  const auto jp = nlohmann::json::parse(p.out), jq = nlohmann::json::parse(q.out);
  EXPECT_EQ(jp["controller"], "policy:zero.json");
  EXPECT_EQ(jp["summary"], jq["summary"]);
  const auto cp = test::read_csv(dir_ / "p.csv"), cq = test::read_csv(dir_ / "q.csv");
  ASSERT_EQ(cp.rows.size(), cq.rows.size());
  for (std::size_t i = 0; i < cp.rows.size(); ++i) {
    EXPECT_EQ(cp.text(i, "final_step_change"), cq.text(i, "final_step_change")) << i;
    EXPECT_EQ(cp.text(i, "steps_walked"), cq.text(i, "steps_walked")) << i;
  }
}

// Rough terrain (issue 26): each case on its own slope stream, success = walked every step; flat is
// the run of before; neither threads nor lanes change a bit of it.
TEST_F(Cli, EvaluateOnRoughTerrainWalksEachCaseOnItsOwnSlopes) {
  const std::string base = std::string("evaluate --controller passive ") + kSmallSet;
  ASSERT_EQ(run(base + " --out plain.csv").code, 0);
  ASSERT_EQ(run(base + " --terrain flat --out flat.csv").code, 0);
  EXPECT_EQ(slurp(dir_ / "plain.csv"), slurp(dir_ / "flat.csv"));
  auto flat_meta = nlohmann::json::parse(slurp(dir_ / "flat.meta.json"));
  auto plain_meta = nlohmann::json::parse(slurp(dir_ / "plain.meta.json"));
  EXPECT_FALSE(flat_meta.contains("terrain"));
  for (const char* k : {"command_line", "file", "output_set"}) flat_meta.erase(k), plain_meta.erase(k);
  EXPECT_EQ(flat_meta, plain_meta);

  const std::string rough = base + " --terrain normal:sd=0.01 --terrain-seed 5";
  const CliRun r = run(rough + " --threads 1 --lanes 1 --json --out r1.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["terrain"]["spec"], "normal:sd=0.01");
  EXPECT_EQ(j["terrain"]["seed"], 5);
  const auto meta = nlohmann::json::parse(slurp(dir_ / "r1.meta.json"));
  EXPECT_EQ(meta["terrain"]["kind"], "normal");
  EXPECT_EQ(meta["terrain"]["preview"], "step");
  EXPECT_NE(meta["evaluation_set"]["definition"].get<std::string>().find("success: walked all steps"),
            std::string::npos);
  EXPECT_NE(slurp(dir_ / "r1.csv"), slurp(dir_ / "plain.csv"));
  const auto c1 = test::read_csv(dir_ / "r1.csv");
  int walked = 0;
  for (std::size_t i = 0; i < c1.rows.size(); ++i) {
    const bool all = c1.num(i, "steps_walked") == 30;
    walked += all;
    EXPECT_EQ(c1.text(i, "success"), all ? "true" : "false") << i;  // success: walked every step
  }
  EXPECT_GT(walked, 0);
  EXPECT_EQ(j["summary"]["successes"], walked);

  // Threads and lanes: the same bits (lanes above 1 among themselves; lanes 1, the scalar path, to rounding).
  ASSERT_EQ(run(rough + " --threads 2 --lanes 1 --out r2.csv").code, 0);
  EXPECT_EQ(slurp(dir_ / "r1.csv"), slurp(dir_ / "r2.csv"));
  ASSERT_EQ(run(rough + " --threads 1 --out l1.csv").code, 0);
  ASSERT_EQ(run(rough + " --threads 2 --out l2.csv").code, 0);
  EXPECT_EQ(slurp(dir_ / "l1.csv"), slurp(dir_ / "l2.csv"));
  const auto cl = test::read_csv(dir_ / "l1.csv");
  ASSERT_EQ(cl.rows.size(), c1.rows.size());
  for (std::size_t i = 0; i < cl.rows.size(); ++i) {
    EXPECT_EQ(cl.text(i, "outcome"), c1.text(i, "outcome")) << i;
    EXPECT_EQ(cl.text(i, "steps_walked"), c1.text(i, "steps_walked")) << i;
    EXPECT_EQ(cl.text(i, "success"), c1.text(i, "success")) << i;
    EXPECT_NEAR(cl.num(i, "mean_step_period"), c1.num(i, "mean_step_period"), 1e-9) << i;
  }
  // Another seed, other slopes.
  ASSERT_EQ(run(base + " --terrain normal:sd=0.01 --terrain-seed 6 --out r6.csv").code, 0);
  EXPECT_NE(slurp(dir_ / "r6.csv"), slurp(dir_ / "l1.csv"));

  // Without preview a controller that uses the slope (energy shaping) sees only the mean: other walks.
  const std::string energy = std::string("evaluate --controller energy:k=2,ref=0.078 ") + kSmallSet +
                             " --terrain normal:sd=0.01";
  ASSERT_EQ(run(energy + " --out ps.csv").code, 0);
  ASSERT_EQ(run(energy + " --preview none --out pn.csv").code, 0);
  EXPECT_NE(slurp(dir_ / "ps.csv"), slurp(dir_ / "pn.csv"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "pn.meta.json"))["terrain"]["preview"], "none");
}

TEST_F(Cli, EvaluateBadInput) {
  // Policy files live beside the run directory, which must stay empty on bad input.
  const fs::path side = dir_.parent_path() / (dir_.filename().string() + "_policies");
  fs::create_directories(side);
  std::ofstream(side / "corrupt.json") << "{\"format\": \"saunter-policy\", \"version\": 1, \"layers\": [";
  zero_policy("compass-gait").save(side / "compass.json");
  nlohmann::json wrong = zero_policy().to_json();
  wrong["inputs"] = {"theta1", "dtheta1", "dtheta2", "phi"};
  std::ofstream(side / "inputs.json") << wrong.dump();
  zero_policy().save(side / "good.json");

  expect_bad_input("evaluate --out e.csv", "exactly one");
  expect_bad_input("evaluate " + (side / "good.json").string() + " --controller passive --out e.csv", "exactly one");
  expect_bad_input("evaluate " + (side / "corrupt.json").string() + " --out e.csv", "corrupt.json");
  expect_bad_input("evaluate " + (side / "missing.json").string() + " --out e.csv", "missing.json");
  expect_bad_input("evaluate " + (side / "inputs.json").string() + " --out e.csv", "inputs.json");
  expect_bad_input("evaluate " + (side / "good.json").string() + " --model compass-gait --out e.csv", "good.json");
  expect_bad_input("evaluate " + (side / "compass.json").string() + " --model arc-foot --out e.csv", "compass.json");
  expect_bad_input("evaluate --controller pid:3 --out e.csv", "pid:3");
  expect_bad_input("evaluate --controller energy-best:ref=0.1 --out e.csv", "energy-best");
  expect_bad_input("evaluate --controller passive --per-slope -1 --out e.csv", "--per-slope -1");
  expect_bad_input("evaluate --controller passive --slopes 0 --out e.csv", "slopes");
  expect_bad_input("evaluate --controller passive --perturbation 1.5 --out e.csv", "perturbation");
  expect_bad_input("evaluate --controller passive --threads -1 --out e.csv", "--threads");
  expect_bad_input("evaluate --controller passive --slope-min nan --out e.csv", "slope");
  expect_bad_input("evaluate --controller passive --out ''", "--out");
  fs::remove_all(side);
}

}  // namespace
}  // namespace saunter
