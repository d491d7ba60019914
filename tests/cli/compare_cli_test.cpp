// saunter compare end to end: Ctrl-C keeps the finished slopes, --resume ends as a run that never
// stopped, and a refused run leaves no file.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::slurp;
using CompareCli = test::Cli;

TEST_F(CompareCli, CtrlCKeepsTheFinishedSlopesAndResumeCompletesThemIdentically) {
  // Small enough for the sanitizer builds: 5 slopes, each a few tenths of a second in Release.
  const std::string args = "compare --slopes 5 --basin-cells 6 --walk-steps 30 --effort-starts 2 --threads 1";
  const CliRun ref = run(args + " --out ref.csv");
  ASSERT_EQ(ref.code, 0) << ref.err;

  const pid_t pid = spawn(args + " --out c.csv");
  ASSERT_GT(pid, 0);
  const fs::path partial = dir_ / "c.csv.partial";
  ASSERT_TRUE(wait_until([&] { return fs::exists(partial); }));  // written when the first slope is done
  const CliRun sigint = interrupt(pid);
  ASSERT_EQ(sigint.code, 130) << sigint.err;
  EXPECT_NE(sigint.err.find("interrupted"), std::string::npos) << sigint.err;
  EXPECT_NE(sigint.err.find("--resume"), std::string::npos) << sigint.err;
  EXPECT_FALSE(fs::exists(dir_ / "c.csv"));
  ASSERT_TRUE(fs::exists(partial));

  // Without --resume the checkpoint is not overwritten; with other options it is not used.
  const std::string kept = slurp(partial);
  CliRun r = run(args + " --out c.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  r = run("compare --slopes 5 --basin-cells 6 --walk-steps 31 --effort-starts 2 --out c.csv --resume");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("walk_steps"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(partial), kept);

  // Resumed on another thread count: the same file as the run that never stopped.
  r = run("compare --slopes 5 --basin-cells 6 --walk-steps 30 --effort-starts 2 --threads 2 --out c.csv --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "c.csv"), slurp(dir_ / "ref.csv"));
  EXPECT_FALSE(fs::exists(partial));
  const auto meta = nlohmann::json::parse(slurp(dir_ / "c.meta.json"));
  EXPECT_GE(meta["resumed_slopes"].get<long>(), 1);
  EXPECT_LT(meta["resumed_slopes"].get<long>(), 5);
}

// Rough terrain (issue 26) under the walks from a, b and the perturbed starts: their columns change,
// the gait, its radius and the basin (of the flat slope) do not; flat is the run of before; the
// thread count changes nothing.
TEST_F(CompareCli, OnRoughTerrainTheWalksChangeAndTheGaitColumnsDoNot) {
  const std::string args = "compare --controller passive --controller torque:0.1 --slopes 2 --slope-min 0.06 "
                           "--slope-max 0.1 --basin-cells 4 --basin-steps 10 --walk-steps 30 --effort-starts 3";
  ASSERT_EQ(run(args + " --out plain.csv").code, 0);
  ASSERT_EQ(run(args + " --terrain flat --out flat.csv").code, 0);
  EXPECT_EQ(slurp(dir_ / "plain.csv"), slurp(dir_ / "flat.csv"));
  EXPECT_FALSE(nlohmann::json::parse(slurp(dir_ / "flat.meta.json")).contains("terrain"));

  const std::string rough = args + " --terrain normal:sd=0.01 --terrain-seed 3";
  const CliRun r = run(rough + " --threads 1 --json --out r1.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["terrain"]["spec"], "normal:sd=0.01");
  const auto meta = nlohmann::json::parse(slurp(dir_ / "r1.meta.json"));
  EXPECT_EQ(meta["terrain"]["seed"], 3);
  EXPECT_NE(meta["terrain"]["walks"].get<std::string>().find("flat slope"), std::string::npos);
  ASSERT_EQ(run(rough + " --threads 2 --out r2.csv").code, 0);
  EXPECT_EQ(slurp(dir_ / "r1.csv"), slurp(dir_ / "r2.csv"));

  const auto p = test::read_csv(dir_ / "plain.csv"), q = test::read_csv(dir_ / "r1.csv");
  ASSERT_EQ(p.rows.size(), q.rows.size());
  bool walks_changed = false;
  for (std::size_t i = 0; i < p.rows.size(); ++i) {
    for (const char* c : {"gait", "stable", "spectral_radius", "basin_fraction", "gait_period", "step_length"})
      EXPECT_EQ(p.text(i, c), q.text(i, c)) << i << " " << c;
    for (const char* c : {"outcome_a", "outcome_b", "walk_u_rms", "walk_cost_of_transport", "walk_steps_walked"})
      walks_changed |= p.text(i, c) != q.text(i, c);
    // The section never settles on rough ground: a walk that does not fall is "walking".
    EXPECT_NE(q.text(i, "outcome_a"), "converged") << i;
  }
  EXPECT_TRUE(walks_changed);
}

TEST_F(CompareCli, ARefusedControllerLeavesNoFile) {
  const CliRun r = run("compare --controller policy:missing.json --slopes 2 --basin-cells 4 --out c.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "c.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "c.csv.partial"));
  const CliRun nothing = run("compare --slopes 2 --out c.csv --resume");
  EXPECT_EQ(nothing.code, 2) << nothing.err;
  EXPECT_NE(nothing.err.find("no checkpoint"), std::string::npos) << nothing.err;
}

}  // namespace
}  // namespace saunter
