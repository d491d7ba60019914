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
  // The first eight columns keep their names (plots read them by name); the rest were added.
  const std::vector<std::string> sh{"slope",          "status",           "fall_reason",     "fall_step",
                                    "period_estimate", "lyapunov",        "mean_step_period", "distinct_points",
                                    "regime",         "transient_steps",  "settled",         "lyapunov_error",
                                    "lyapunov_steps", "gait",             "gait_spectral_radius"};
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
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --transient-max -1", "--transient-max");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --lyapunov-steps 10", "--lyapunov-steps");
  expect_bad_input(base + "--slope-min 0.01 --slope-max 0.02 --slopes 5 --mode continue --chunks 0", "--chunks");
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

// Issue 12: next to a period doubling (a multiplier near -1) a 200-step transient has not decayed.
// Both slopes start where the README's continuation had arrived at the previous grid slope; the
// code as found labelled them "chaotic" (Lyapunov +0.033 and +0.049).
TEST_F(BifurcationCli, TheTransientRunsUntilTheOrbitHasSettled) {
  CliRun r = run("bifurcation --model arc-foot --slope-min 0.1389 --slope-max 0.1389 --slopes 1 "
                 "--init 0.4978450917,-1.7316651723,3.9468694781 --out o.csv --summary s.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["counts"]["period_1"], 1) << r.out;
  auto sum = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(sum.text(0, "regime"), "period");
  EXPECT_EQ(sum.text(0, "settled"), "true");
  EXPECT_GT(sum.num(0, "transient_steps"), 200);  // it needed more than the minimum
  EXPECT_LT(sum.num(0, "lyapunov"), 0.0);
  EXPECT_EQ(test::read_csv(dir_ / "o.csv").num(0, "step"), sum.num(0, "transient_steps") + 1);

  r = run("bifurcation --model simplest --slope-min 0.01512 --slope-max 0.01512 --slopes 1 "
          "--init 0.237045892,-0.231827488 --out o.csv --summary s.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  sum = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(sum.text(0, "regime"), "period") << r.out;
  EXPECT_EQ(sum.text(0, "period_estimate"), "2");
  EXPECT_EQ(sum.text(0, "settled"), "true");
}

// Issue 12: an orbit that has not settled is chaotic only if its exponent is positive beyond its
// uncertainty. With the transient fixed at 200 steps (--transient-max 0, as the code was), the
// walk at 0.1389 is still converging; the code as found called its 64-step estimate of +0.033 chaos.
TEST_F(BifurcationCli, AnUnsettledOrbitIsNotCalledChaoticWithoutAClearlyPositiveExponent) {
  CliRun r = run("bifurcation --model arc-foot --slope-min 0.1389 --slope-max 0.1389 --slopes 1 --transient-max 0 "
                 "--init 0.4978450917,-1.7316651723,3.9468694781 --out o.csv --summary s.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  auto sum = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(sum.text(0, "settled"), "false");
  EXPECT_EQ(sum.num(0, "transient_steps"), 200);
  EXPECT_EQ(sum.text(0, "regime"), "unsettled") << r.out;
  EXPECT_NE(r.out.find("unsettled"), std::string::npos) << r.out;
  EXPECT_GE(sum.num(0, "lyapunov_steps"), 1100);
  EXPECT_GT(sum.num(0, "lyapunov_error"), 0.0);
  EXPECT_LE(sum.num(0, "lyapunov"), 3 * sum.num(0, "lyapunov_error"));
  EXPECT_EQ(sum.text(0, "period_estimate"), "");

  // Real chaos passes the test: the simplest walker at 0.0187 (exponent about +0.31).
  r = run("bifurcation --model simplest --slope-min 0.0187 --slope-max 0.0187 --slopes 1 --out o.csv --summary s.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  sum = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(sum.text(0, "regime"), "chaotic") << r.out;
  EXPECT_EQ(sum.text(0, "settled"), "false");
  EXPECT_GT(sum.num(0, "lyapunov"), 3 * sum.num(0, "lyapunov_error"));
  EXPECT_NEAR(sum.num(0, "lyapunov"), 0.31, 0.1);
}

// Issue 12: the default chunking of --mode continue split the slopes into one chunk per thread,
// so the diagram depended on the machine. Every file must be the same for any thread count.
TEST_F(BifurcationCli, ThreadCountDoesNotChangeAnyOutput) {
  for (const std::string mode : {"continue", "fixed"}) {
    const std::string args = "bifurcation --model simplest --slope-min 0.0142 --slope-max 0.0182 --slopes 8 "
                             "--record 16 --mode " + mode;
    const CliRun one = run(args + " --threads 1 --out o1.csv --summary s1.csv");
    ASSERT_EQ(one.code, 0) << one.err;
    const CliRun two = run(args + " --threads 2 --out o2.csv --summary s2.csv");
    ASSERT_EQ(two.code, 0) << two.err;
    EXPECT_EQ(slurp(dir_ / "o1.csv"), slurp(dir_ / "o2.csv")) << mode;
    EXPECT_EQ(slurp(dir_ / "s1.csv"), slurp(dir_ / "s2.csv")) << mode;
    auto text = [](std::string s) { return s.substr(0, s.find("wrote")); };  // the file names differ
    EXPECT_EQ(text(one.out), text(two.out)) << mode;
    auto m1 = nlohmann::json::parse(slurp(dir_ / "o1.meta.json")), m2 = nlohmann::json::parse(slurp(dir_ / "o2.meta.json"));
    EXPECT_EQ(m1["chunks"], m2["chunks"]) << mode;
  }
}

// Issue 12: "fell" said nothing about whether a gait exists. From Table 3 state a the walker falls
// at 0.03-0.06, where the period-1 gait continued from 0.078 exists and is stable: the start misses
// its basin. By default the diagram starts on that gait and walks it.
TEST_F(BifurcationCli, AFallSaysWhetherAStableGaitExistsThere) {
  const std::string args = "bifurcation --model arc-foot --slope-min 0.03 --slope-max 0.06 --slopes 3 --out o.csv "
                           "--summary s.csv --json";
  CliRun r = run(args + " --init a");
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["counts"]["missed_gait"], 3) << r.out;
  EXPECT_FALSE(j["counts"].contains("fell")) << r.out;
  auto sum = test::read_csv(dir_ / "s.csv");
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(sum.text(i, "status"), "fell");
    EXPECT_EQ(sum.text(i, "regime"), "missed_gait");
    EXPECT_EQ(sum.text(i, "gait"), "stable");
    EXPECT_LT(sum.num(i, "gait_spectral_radius"), 1.0);
  }
  r = run(args);  // the default start: each slope's gait
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["counts"]["period_1"], 3) << r.out;
  EXPECT_EQ(j["start_on_gait"], true);
  sum = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(sum.text(0, "transient_steps"), "200");  // on the gait from the first step

  // Where the period-1 gait is unstable (past the simplest walker's cascade) a fall is "fell".
  r = run("bifurcation --model simplest --slope-min 0.0195 --slope-max 0.0195 --slopes 1 --out o.csv --summary s.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  sum = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(sum.text(0, "status"), "fell");
  EXPECT_EQ(sum.text(0, "regime"), "fell");
  EXPECT_EQ(sum.text(0, "gait"), "unstable");
  EXPECT_NE(r.out.find("fell (no stable period-1 gait)"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace saunter
