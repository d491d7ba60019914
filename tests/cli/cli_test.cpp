// End-to-end: the saunter executable as a user runs it.
#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "saunter/sim/simd_target.hpp"
#include "scoped_env.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using test::Cli;
using test::CliRun;
using test::slurp;

TEST_F(Cli, SimulatesTable3StateAWithTrajectoryAndMetadata) {
  const CliRun r = run("simulate --init a --steps 12 --out steps.csv --trajectory traj.csv --dt 0.02");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("slope 0.078"), std::string::npos) << r.out;
  const auto steps = test::read_csv(dir_ / "steps.csv");
  const std::vector<std::string> head{"step", "t", "slope", "theta1", "dtheta1", "dtheta2", "step_period",
                                      "step_length", "energy_loss", "work", "effort", "status", "fall_reason"};
  EXPECT_EQ(steps.header, head);
  ASSERT_GE(steps.rows.size(), 2u);
  EXPECT_EQ(steps.num(0, "theta1"), 0.37149);
  EXPECT_EQ(steps.text(0, "status"), "start");
  const auto meta = nlohmann::json::parse(slurp(dir_ / "steps.meta.json"));
  EXPECT_NE(meta["command_line"].get<std::string>().find("--init a"), std::string::npos);
  EXPECT_EQ(meta["model"]["parameters"]["r"], 0.3);
  EXPECT_EQ(meta["controller"]["type"], "passive");
  EXPECT_TRUE(meta["seed"].is_null());
  EXPECT_EQ(meta["slope"], 0.078);
  const auto traj = test::read_csv(dir_ / "traj.csv");
  const std::vector<std::string> th{"step", "t", "theta1", "theta2", "dtheta1", "dtheta2", "hip_x", "hip_y", "u"};
  EXPECT_EQ(traj.header, th);
  EXPECT_GT(traj.rows.size(), 10u);
  EXPECT_TRUE(fs::exists(dir_ / "traj.meta.json"));
}

TEST_F(Cli, JsonIsOneDocumentOnStdout) {
  const CliRun r = run("simulate --model simplest --steps 5 --json --out s.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if anything else is printed
  EXPECT_EQ(j["steps_walked"], 5);
  EXPECT_EQ(j["status"], "walked");
  EXPECT_NEAR(j["final_section"]["theta"].get<double>(), 0.20031090049483, 1e-9);
}

TEST_F(Cli, FallIsAResultNotAnError) {
  const CliRun r = run("simulate --model simplest --init 0.2,-0.01 --slope 0.009 --steps 3 --out s.csv");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("walked_backward"), std::string::npos) << r.out;
  const auto steps = test::read_csv(dir_ / "s.csv");
  EXPECT_EQ(steps.text(1, "status"), "fell");
  EXPECT_EQ(steps.text(1, "fall_reason"), "walked_backward");
}

TEST_F(Cli, ModelsListsParametersWithUnits) {
  const CliRun r = run("models --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 4u);
  EXPECT_EQ(j[0]["name"], "arc-foot");
  EXPECT_EQ(j[0]["parameters"][0]["unit"], "kg");
}

TEST_F(Cli, BadInputGetsOneLineAndExitCode2) {
  expect_bad_input("simulate --model hexapod --out s.csv", "hexapod");
  expect_bad_input("simulate --steps -3 --out s.csv", "--steps");
  expect_bad_input("simulate --slope nan --out s.csv", "slope");
  expect_bad_input("simulate --init 0.3,nan,1 --slope 0.1 --out s.csv", "--init");
  expect_bad_input("simulate --init 0.3,-1 --slope 0.1 --out s.csv", "3 values");
  expect_bad_input("simulate --init -0.2,-1,1 --slope 0.1 --out s.csv", "below the ground");
  expect_bad_input("simulate --params /nonexistent/p.toml --out s.csv", "p.toml");
  expect_bad_input("simulate --rtol 0 --out s.csv", "rtol");
  expect_bad_input("simulate --integrator rk4 --out s.csv", "rk4");
  expect_bad_input("simulate --model simplest --torque 0.1 --out s.csv", "actuator");
  expect_bad_input("simulate --no-such-flag", "no-such-flag");
  std::ofstream(dir_ / "bad.toml") << "model = \"arc-foot\"\n[parameters]\nl2 = 0.9\n";
  const CliRun r = run("simulate --params bad.toml --out s.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("l2"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s.csv"));
}

// Nonsense that parses: refused by one check for every subcommand and flag.
TEST_F(Cli, EmptyValuesNegativeSeedsAndReadOnlyOutputsAreRefused) {
  expect_bad_input("bifurcation --slope-min 0.07 --slope-max 0.08 --slopes 2 --summary ''", "--summary");
  expect_bad_input("basin --axes '' --cells 4", "--axes");
  expect_bad_input("fixed-point --slope 0.078 --seed -1", "--seed -1");
  expect_bad_input("learning-study --first-seed -1 --out st", "--first-seed");
  expect_bad_input("train --eval-seed -3 --out p.json", "--eval-seed");
  expect_bad_input("simulate --t-max 1e300", "--t-max");
  expect_bad_input("continue --slope 0.078 --slope-min 0.07 --slope-max 0.08 --step inf", "--step");
  std::ofstream(dir_ / "s.csv") << "keep me\n";
  fs::permissions(dir_ / "s.csv", fs::perms::owner_read | fs::perms::group_read);
  const CliRun r = run("simulate --steps 2 --out s.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("read-only"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "s.csv"), "keep me\n");
  EXPECT_FALSE(fs::exists(dir_ / "steps.csv"));
}

// Requests that cannot fit are refused before any work, with how much they would take.
TEST_F(Cli, SizesThatCannotFitAreRefusedUpFront) {
  ::setenv("SAUNTER_MEMORY_LIMIT", "2000000000", 1);
  expect_bad_input("simulate --model rimless --steps 2000000000", "--steps 2000000000");
  expect_bad_input("simulate --dt 1e-9 --trajectory t.csv", "--dt");
  expect_bad_input("train --replay-capacity 1000000000 --out p.json", "replay buffer");
  expect_bad_input("evaluate --controller passive --slopes 1000000000", "--slopes 1000000000");
  expect_bad_input("evaluate --controller passive --per-slope 1000000000", "--per-slope");
  expect_bad_input("compare --slopes 100000000", "--slopes");
  expect_bad_input("fixed-point --slope 0.078 --period 2000000000", "--period");
  expect_bad_input("basin --pixel 64 --cells 700", "16384");
  ::unsetenv("SAUNTER_MEMORY_LIMIT");
  ::setenv("SAUNTER_DISK_LIMIT", "100000", 1);
  expect_bad_input("simulate --model rimless --steps 100000", "on disk");
  ::unsetenv("SAUNTER_DISK_LIMIT");
}

}  // namespace
}  // namespace saunter

namespace saunter {
namespace {

// A write that fails part-way (here the file-size limit, as a full disk would) is a failed run:
// exit 1, one line naming the file, the earlier file intact and no temporary left behind.
TEST_F(Cli, AFailedWriteNamesTheFileAndKeepsTheEarlierOutput) {
  std::ofstream(dir_ / "s.csv") << "old\n";
  const std::string cmd = "cd '" + dir_.string() + "' && ulimit -f 1 && trap '' XFSZ && exec '" SAUNTER_EXE
                          "' simulate --steps 300 --out s.csv > stdout.txt 2> stderr.txt";
  const int status = std::system(("sh -c \"" + cmd + "\"").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = slurp(dir_ / "stderr.txt");
  EXPECT_EQ(err.rfind("saunter: error: cannot write ", 0), 0u) << err;
  EXPECT_NE(err.find("s.csv"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(slurp(dir_ / "s.csv"), "old\n");
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// The steps CSV fits under the limit, the trajectory does not: neither is replaced, so the earlier
// run's two files stay together (issue 31, item 3), and plot tells a mixed set from a whole one.
TEST_F(Cli, AFailedWriteLeavesTheEarlierSet) {
  ASSERT_EQ(run("simulate --steps 3 --out s.csv --trajectory t.csv").code, 0);
  const std::string steps = slurp(dir_ / "s.csv"), traj = slurp(dir_ / "t.csv"), meta = slurp(dir_ / "s.meta.json");
  ASSERT_LT(steps.size(), 4000u);
  const std::string cmd = "cd '" + dir_.string() + "' && ulimit -f 8 && trap '' XFSZ && exec '" SAUNTER_EXE
                          "' simulate --steps 4 --dt 0.0005 --out s.csv --trajectory t.csv > stdout.txt 2> stderr.txt";
  const int status = std::system(("sh -c \"" + cmd + "\"").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << slurp(dir_ / "stderr.txt");
  EXPECT_NE(slurp(dir_ / "stderr.txt").find("t.csv"), std::string::npos) << slurp(dir_ / "stderr.txt");
  EXPECT_EQ(slurp(dir_ / "s.csv"), steps);
  EXPECT_EQ(slurp(dir_ / "t.csv"), traj);
  EXPECT_EQ(slurp(dir_ / "s.meta.json"), meta);
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  EXPECT_NE(meta.find("\"output_set\""), std::string::npos) << meta;

  // Another run's trajectory beside this run's record: plot refuses the steps CSV and names why.
  ASSERT_EQ(run("simulate --steps 5 --out other.csv --trajectory other_t.csv").code, 0);
  fs::copy_file(dir_ / "other_t.csv", dir_ / "t.csv", fs::copy_options::overwrite_existing);
  const CliRun p = run("plot s.csv");
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_NE(p.err.find("t.csv was changed or belongs to another run"), std::string::npos) << p.err;
}

}  // namespace
}  // namespace saunter

namespace saunter {
namespace {

TEST_F(Cli, OutputFoldersAreCreated) {
  const CliRun r = run("simulate --steps 3 --out new/deeper/s.csv --trajectory new/t.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "new/deeper/s.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "new/deeper/s.meta.json"));
  EXPECT_TRUE(fs::exists(dir_ / "new/t.csv"));
}

TEST_F(Cli, TrainRefusesToReplaceATrainedPolicy) {
  const std::string args = "train --budget 100-updates --warmup 50 --batch 16 --hidden 8 --eval-every 100 "
                           "--eval-slopes 2 --eval-per-slope 1 --episode-steps 20 --out p.json --log c.csv";
  ASSERT_EQ(run(args).code, 0);
  const std::string before = slurp(dir_ / "p.json");
  const CliRun again = run(args);
  EXPECT_EQ(again.code, 2) << again.err;
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(dir_ / "p.json"), before);
  EXPECT_EQ(run(args + " --force").code, 0);
}

// --version names the build (its -march among it); on a CPU without an extension that build uses,
// the program stops in one line naming it, exit 2, before any work (cli/cpu_check.cpp), instead of
// dying of SIGILL. The CPU's lack is pretended through the check's test hook.
TEST_F(Cli, VersionNamesTheBuildAndACpuWithoutItsExtensionsIsRefusedInOneLine) {
  const CliRun v = run("--version");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("saunter "), std::string::npos);
  // "(compiler, build type, flags)": Release here, Sanitize in the sanitizer stages.
  EXPECT_NE(v.out.find(" ("), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("-march="), std::string::npos) << v.out;
  if (v.out.find("-march=x86-64-v3") == std::string::npos) GTEST_SKIP() << "a build without -march=x86-64-v3: " << v.out;
  for (const char* ext : {"avx2", "fma"}) {
    const test::ScopedEnv pretend("SAUNTER_CPU_CHECK_PRETEND_MISSING", std::string(ext));
    const CliRun r = run("simulate --out s.csv");
    EXPECT_EQ(r.code, 2) << ext;
    EXPECT_EQ(r.err, std::string("saunter: error: this CPU lacks ") + ext +
                         ", which this build of saunter was compiled to use (SAUNTER_ARCH = x86-64-v3); build it on or "
                         "for this machine: cmake -DSAUNTER_ARCH=x86-64 (or native) ...\n");
    EXPECT_FALSE(fs::exists(dir_ / "s.csv"));
  }
}

TEST_F(Cli, SaunterSimdForcesTheEnsemblesTargetAndABadOneIsRefusedInOneLine) {
  {
    const test::ScopedEnv simd("SAUNTER_SIMD", std::string("scalar"));
    const CliRun v = run("--version");
    ASSERT_EQ(v.code, 0) << v.err;
    EXPECT_NE(v.out.find("; SIMD scalar (this CPU runs "), std::string::npos) << v.out;
    ASSERT_EQ(run("basin --cells 4 --steps 5 --out b.csv").code, 0);
    EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "b.meta.json"))["simd"], "scalar");
    EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "b.meta.json"))["lanes"], 1);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  {
    const test::ScopedEnv simd("SAUNTER_SIMD", std::string("avx3"));
    std::string allowed;  // "avx512, avx2, sse2 or scalar" where all three kernels are built
    const std::vector<SimdTarget> built = built_simd_targets();
    for (std::size_t i = 0; i < built.size(); ++i)
      allowed += (i ? (i + 1 == built.size() ? " or " : ", ") : "") + std::string(to_string(built[i]));
    expect_bad_input("simulate --out s.csv", "SAUNTER_SIMD avx3: must be " + allowed + "\n");
    expect_bad_input("--version", "SAUNTER_SIMD avx3");
  }
  const std::vector<SimdTarget> built = built_simd_targets();
  if (std::find(built.begin(), built.end(), SimdTarget::avx512) != built.end()) {
    // A target the processor lacks: refused naming what it has, not a crash on an illegal instruction.
    const test::ScopedEnv simd("SAUNTER_SIMD", std::string("avx512"));
    const test::ScopedEnv pretend("SAUNTER_CPU_CHECK_PRETEND_MISSING", std::string("avx512f"));
    expect_bad_input("simulate --out s.csv", "SAUNTER_SIMD avx512: this processor cannot run it (it has sse2");
  }
}

}  // namespace
}  // namespace saunter
