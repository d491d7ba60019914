// saunter fixed-point and saunter continue end to end.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

using test::Cli;
using test::CliRun;
using test::slurp;

TEST_F(Cli, FixedPointWithoutGuessFindsAndClassifiesBothGarciaGaits) {
  const CliRun r = run("fixed-point --model simplest --slope 0.009 --json --out fp.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["fixed_points"].size(), 2u);
  const auto& stable = j["fixed_points"][0];
  EXPECT_TRUE(stable["stable"].get<bool>());
  EXPECT_NEAR(stable["state"]["theta"].get<double>(), 0.20031090049483, 1e-9);
  EXPECT_NEAR(stable["state"]["dtheta"].get<double>(), -0.19983247291764, 1e-9);
  EXPECT_NEAR(stable["multipliers"][0]["re"].get<double>(), -0.1900998, 2e-6);
  const auto& unstable = j["fixed_points"][1];
  EXPECT_FALSE(unstable["stable"].get<bool>());
  EXPECT_NEAR(unstable["state"]["theta"].get<double>(), 0.19393736960624, 1e-9);
  EXPECT_NEAR(unstable["multipliers"][0]["re"].get<double>(), 4.003864, 5e-6);
  EXPECT_EQ(j["seed"], 1);
  const auto csv = test::read_csv(dir_ / "fp.csv");
  EXPECT_EQ(csv.rows.size(), 2u);
  EXPECT_EQ(csv.text(0, "status"), "converged");
  const auto meta = nlohmann::json::parse(slurp(dir_ / "fp.meta.json"));
  EXPECT_EQ(meta["seed"], 1);
}

TEST_F(Cli, FixedPointNewtonFailureIsAStatus) {
  const CliRun r = run("fixed-point --model simplest --slope 0.009 --guess 0.2,-0.01 --out fp.csv");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("fell"), std::string::npos) << r.out;
}

TEST_F(Cli, ContinueFindsTheSimplestWalkerCascade) {
  const CliRun r = run("continue --model simplest --max-period 4 --json --out b.csv --special s.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_GE(j["cascade"].size(), 2u);
  EXPECT_NEAR(j["cascade"][0].get<double>(), 0.01509, 2e-4);
  const auto s = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(s.text(0, "type"), "period_doubling");
  const auto b = test::read_csv(dir_ / "b.csv");
  EXPECT_GT(b.rows.size(), 50u);
  EXPECT_EQ(b.header[4], "theta");
  EXPECT_TRUE(std::filesystem::exists(dir_ / "b.meta.json"));
}

TEST_F(Cli, CompareWritesOneRowPerControllerAndSlope) {
  const CliRun r = run("compare --model simplest --slope-min 0.009 --slopes 1 --basin-cells 6 --basin-steps 20 --json --out c.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 1u);
  EXPECT_TRUE(j["rows"][0]["stable"].get<bool>());
  EXPECT_NEAR(j["rows"][0]["spectral_radius"].get<double>(), 0.58911, 1e-4);
  EXPECT_EQ(j["rows"][0]["outcome_a"], "n/a");  // Table 3 is for the 3-D section
  const auto csv = test::read_csv(dir_ / "c.csv");
  EXPECT_EQ(csv.rows.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "c.meta.json"));
}

TEST_F(Cli, AnalysisBadInput) {
  expect_bad_input("compare --slope-min 0.2 --slope-max 0.1 --out c.csv", "slope");
  expect_bad_input("compare --controller pid:3 --slopes 1 --out c.csv", "pid:3");
  expect_bad_input("continue --model simplest --slope-min 0.02 --slope-max 0.01 --out b.csv --special s.csv", "slope-min");
  expect_bad_input("continue --model simplest --period 0 --out b.csv --special s.csv", "--period");
  expect_bad_input("fixed-point --model simplest --slope 0.009 --guess 0.2,-0.2,0.1 --out fp.csv", "2 values");
  expect_bad_input("fixed-point --model simplest --slope 0.009 --period 0 --out fp.csv", "--period");
  expect_bad_input("fixed-point --model simplest --slope nan --out fp.csv", "slope");
  expect_bad_input("fixed-point --model simplest --out fp.csv", "slope");
}

}  // namespace
}  // namespace saunter
