// End-to-end: `saunter bifurcation` as a user runs it, including Ctrl-C and --resume.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using test::Cli;
using test::CliRun;
using test::slurp;

using BifurcationCli = Cli;

long count_lines(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<long>(std::count(s.begin(), s.end(), '\n'));
}

TEST_F(BifurcationCli, JsonIsOneDocumentAndFilesFollowTheVocabulary) {
  const CliRun r = run("bifurcation --model simplest --slope-min 0.009 --slope-max 0.0195 --slopes 22 --mode continue "
                       "--chunks 1 --out orbit.csv --summary summary.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if anything else is printed
  EXPECT_EQ(j["model"], "simplest");
  EXPECT_EQ(j["slopes"], 22);
  EXPECT_EQ(j["mode"], "continue_from_previous");
  EXPECT_GT(j["counts"]["period_1"].get<long>(), 5);
  EXPECT_GT(j["counts"]["period_2"].get<long>(), 0);
  EXPECT_GT(j["counts"]["fell"].get<long>(), 0);
  ASSERT_GE(j["ranges"].size(), 3u);
  EXPECT_EQ(j["ranges"][0]["regime"], "period");
  EXPECT_EQ(j["ranges"][0]["period"], 1);
  EXPECT_EQ(j["ranges"][0]["slope_from"], 0.009);
  EXPECT_EQ(j["ranges"].back()["regime"], "fell");

  const auto orbit = test::read_csv(dir_ / "orbit.csv");
  const std::vector<std::string> oh{"slope", "step", "theta", "dtheta", "step_period", "status", "fall_reason"};
  EXPECT_EQ(orbit.header, oh);
  EXPECT_EQ(orbit.num(0, "slope"), 0.009);
  EXPECT_EQ(orbit.num(0, "step"), 201);
  EXPECT_EQ(orbit.text(0, "status"), "walked");
  const std::size_t last = orbit.rows.size() - 1;
  EXPECT_EQ(orbit.text(last, "status"), "fell");
  EXPECT_EQ(orbit.text(last, "fall_reason"), "hip_too_low");
  EXPECT_EQ(orbit.text(last, "theta"), "");

  const auto sum = test::read_csv(dir_ / "summary.csv");
  const std::vector<std::string> sh{"slope",    "status",           "fall_reason",    "fall_step",
                                    "period_estimate", "lyapunov", "mean_step_period", "distinct_points"};
  EXPECT_EQ(sum.header, sh);
  ASSERT_EQ(sum.rows.size(), 22u);
  EXPECT_EQ(sum.text(0, "period_estimate"), "1");
  EXPECT_NEAR(sum.num(0, "lyapunov"), std::log(0.58911), 1e-3);
  EXPECT_EQ(sum.text(21, "status"), "fell");

  const auto meta = nlohmann::json::parse(slurp(dir_ / "orbit.meta.json"));
  EXPECT_EQ(meta["command"], "bifurcation");
  EXPECT_EQ(meta["slope_count"], 22);
  EXPECT_EQ(meta["record"], 64);
  EXPECT_EQ(meta["chunks"], 1);
  EXPECT_EQ(meta["controller"]["type"], "passive");
  EXPECT_TRUE(meta["seed"].is_null());
  EXPECT_TRUE(fs::exists(dir_ / "summary.meta.json"));
  EXPECT_FALSE(fs::exists(dir_ / "orbit.csv.partial"));  // a finished run leaves no checkpoint
  EXPECT_FALSE(fs::exists(dir_ / "orbit.csv.partial.meta.json"));
}

TEST_F(BifurcationCli, TextSummaryListsTheRegimes) {
  const CliRun r = run("bifurcation --model simplest --slope-min 0.009 --slope-max 0.0095 --slopes 2 --transient 20 "
                       "--record 8 --no-lyapunov --out o.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("period 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote o.csv"), std::string::npos) << r.out;
  const auto orbit = test::read_csv(dir_ / "o.csv");
  EXPECT_EQ(orbit.rows.size(), 16u);
  EXPECT_FALSE(fs::exists(dir_ / "o.csv.partial"));
}

TEST_F(BifurcationCli, BadInputGetsOneLineAndExitCode2) {
  const std::string base = "bifurcation --model simplest --out o.csv ";
  expect_bad_input(base + "--slope-min 0.02 --slope-max 0.01 --slopes 5", "--slope-max");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 0", "--slopes");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --record 0", "--record");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --transient -1", "--transient");
  expect_bad_input(base + "--slope-min nan --slope-max 0.02 --slopes 5", "--slope-min");
  expect_bad_input(base + "--slope-min 0.01 --slope-max inf --slopes 5", "--slope-max");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --init 0.2", "2 values");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --init 0.2,nan", "--init");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --init a", "Table 3");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --mode sideways", "--mode");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --controller torque:1", "actuator");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --resume", "no checkpoint");
  expect_bad_input(base + "--slope-max 0.02 --slopes 5", "slope-min");
  expect_bad_input("bifurcation --model simplest --slope-min 0.01 --slope-max 0.02 --slopes 5 --out /dev/null/o.csv",
                   "/dev/null");
}

TEST_F(BifurcationCli, CtrlCKeepsTheFinishedSlopesAndResumeCompletesThemIdentically) {
  const std::string args = "bifurcation --model simplest --slope-min 0.009 --slope-max 0.0149 --slopes 200 "
                           "--transient 100 --record 32 --mode continue --chunks 2 --threads 2";
  const CliRun ref = run(args + " --out ref.csv --summary ref_summary.csv");
  ASSERT_EQ(ref.code, 0) << ref.err;

  const pid_t pid = spawn(args + " --out o.csv --summary s.csv");
  ASSERT_GT(pid, 0);
  const fs::path done = dir_ / "o.csv.partial.summary";
  wait_until([&] { return fs::exists(done) && count_lines(done) >= 4; });
  const CliRun sigint = interrupt(pid);
  const std::string& err = sigint.err;
  ASSERT_EQ(sigint.code, 130) << err;
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "o.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "s.csv"));
  ASSERT_TRUE(fs::exists(dir_ / "o.csv.partial"));
  ASSERT_TRUE(fs::exists(dir_ / "o.csv.partial.meta.json"));
  const long kept = count_lines(done) - 1;
  EXPECT_GE(kept, 3);
  EXPECT_LT(kept, 200);

  // Without --resume the checkpoint is not overwritten; with other parameters it is not used.
  const std::string partial = slurp(dir_ / "o.csv.partial");
  CliRun r = run(args + " --out o.csv --summary s.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  r = run("bifurcation --model simplest --slope-min 0.009 --slope-max 0.015 --slopes 200 --transient 100 --record 32 "
          "--mode continue --chunks 2 --out o.csv --resume");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("slope_max"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "o.csv.partial"), partial);

  r = run(args + " --out o.csv --summary s.csv --resume --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["resumed_slopes"].get<long>(), kept);
  EXPECT_EQ(slurp(dir_ / "o.csv"), slurp(dir_ / "ref.csv"));
  EXPECT_EQ(slurp(dir_ / "s.csv"), slurp(dir_ / "ref_summary.csv"));
  EXPECT_FALSE(test::fs::exists(dir_ / "o.csv.partial"));
  EXPECT_FALSE(fs::exists(dir_ / "o.csv.partial.summary"));
  EXPECT_FALSE(fs::exists(dir_ / "o.csv.partial.meta.json"));
}

}  // namespace
}  // namespace saunter
