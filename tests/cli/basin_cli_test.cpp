// End-to-end: `saunter basin` and `saunter basin-sweep` as a user runs them: files and their
// vocabulary, the PNG, bad input, Ctrl-C and --resume; on rough terrain (--terrain), survival labels,
// simulate's verdict for a cell's start, the cell mappings' refusal and resuming only on the same ground.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "saunter/io/png_image.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using test::Cli;
using test::CliRun;
using test::slurp;

using BasinCli = Cli;

const std::string kSimplest = "basin --model simplest --slope 0.009 --init 0.20031090049483,-0.19983247291764 ";
const std::string kArc =
    "basin --model arc-foot --slope 0.078 --init 0.39946283421933887,-1.6331256938020737,1.7518529674884624 ";

long count_lines(const fs::path& p) {
  const std::string s = slurp(p);
  return static_cast<long>(std::count(s.begin(), s.end(), '\n'));
}

TEST_F(BasinCli, DirectMapWritesCellsAttractorsMetaAndImage) {
  const CliRun r = run(kSimplest + "--span1 0.1 --span2 0.05 --cells 31,21 --pixel 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if anything else is printed
  EXPECT_EQ(j["model"], "simplest");
  EXPECT_EQ(j["method"], "direct");
  EXPECT_EQ(j["counts"]["total"], 31 * 21);
  ASSERT_EQ(j["attractors"].size(), 1u);
  EXPECT_EQ(j["attractors"][0]["period"], 1);
  EXPECT_NEAR(j["attractors"][0]["orbit"][0]["theta"].get<double>(), 0.20031090049483, 1e-8);
  EXPECT_EQ(j["png"], "basin.png");

  const auto cells = test::read_csv(dir_ / "basin.csv");
  EXPECT_EQ(cells.header, (std::vector<std::string>{"ix", "iy", "theta", "dtheta", "label", "attractor",
                                                    "steps_to_converge", "steps_to_fall", "fall_reason", "probability"}));
  ASSERT_EQ(cells.rows.size(), 651u);
  long converged = 0;
  for (std::size_t i = 0; i < cells.rows.size(); ++i) converged += cells.text(i, "label") == "converged";
  EXPECT_EQ(converged, j["counts"]["converged"].get<long>());
  const auto att = test::read_csv(dir_ / "basin_attractors.csv");
  ASSERT_EQ(att.rows.size(), 1u);
  EXPECT_EQ(att.num(0, "cells"), converged);

  const auto meta = nlohmann::json::parse(slurp(dir_ / "basin.meta.json"));
  EXPECT_EQ(meta["command"], "basin");
  EXPECT_EQ(meta["method"], "direct");
  EXPECT_TRUE(meta["seed"].is_null());
  EXPECT_EQ(meta["grid"]["axes"][0]["name"], "theta");
  EXPECT_EQ(meta["grid"]["axes"][0]["cells"], 31);
  EXPECT_DOUBLE_EQ(meta["image"]["axes"][1]["lo"].get<double>(), -0.19983247291764 - 0.05);
  EXPECT_EQ(meta["image"]["axes"][1]["image_direction"], "bottom to top");
  EXPECT_EQ(meta["image"]["width"], 62);
  EXPECT_TRUE(fs::exists(dir_ / "basin_attractors.meta.json"));
  EXPECT_FALSE(fs::exists(dir_ / "basin.csv.partial"));
  EXPECT_FALSE(fs::exists(dir_ / "basin.csv.partial.meta.json"));

  PngText text;
  const RgbImage img = read_png(dir_ / "basin.png", &text);
  EXPECT_EQ(img.width(), 62);
  EXPECT_EQ(img.height(), 42);
  // The gait's own cell (the middle one, ix 15, iy 10 of the 31 x 21 grid) in the attractor's colour.
  const std::string conv = meta["image"]["palette"]["converged"][0];
  const Rgb px = img.at(2 * 15, 2 * (20 - 10));
  char hex[8];
  std::snprintf(hex, sizeof hex, "#%02x%02x%02x", px.r, px.g, px.b);
  EXPECT_EQ(std::string(hex), conv);
  EXPECT_EQ(cells.text(10 * 31 + 15, "label"), "converged");
  EXPECT_EQ(cells.text(10 * 31 + 15, "steps_to_converge"), "0");
  bool has_axes = false;
  for (const auto& [k, v] : text) has_axes = has_axes || (k == "saunter-basin" && v.find("theta") != std::string::npos);
  EXPECT_TRUE(has_axes);
}

TEST_F(BasinCli, CellMappingsAndThreeAxisMaps) {
  CliRun r = run(kSimplest + "--range1 0.17 0.23 --range2 -0.23 -0.17 --cells 20 --method gcm --samples 2 --out g.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gcm map"), std::string::npos) << r.out;
  const auto g = test::read_csv(dir_ / "g.csv");
  ASSERT_EQ(g.rows.size(), 400u);
  EXPECT_NE(g.text(0, "probability"), "");
  EXPECT_TRUE(fs::exists(dir_ / "g.png"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "g.meta.json"))["samples_per_axis"], 2);

  r = run(kArc + "--axes theta1,dtheta1,dtheta2 --range1 0.05 0.75 --range2 -3.5 -0.5 --range3 1.5 2.0 --cells 6 "
                 "--method cell --out box.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["counts"]["total"], 216);
  EXPECT_TRUE(j["png"].is_null());
  EXPECT_FALSE(fs::exists(dir_ / "box.png"));
  const auto box = test::read_csv(dir_ / "box.csv");
  EXPECT_EQ(box.header[2], "iz");
  EXPECT_EQ(box.rows.size(), 216u);

  r = run(kArc + "--range1 0.05 0.75 --range2 -3.5 -0.5 --cells 10 --method cell --out slice.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["counts"]["total"], 100);
  const auto sm = nlohmann::json::parse(slurp(dir_ / "slice.meta.json"));
  ASSERT_TRUE(sm["mapped_grid"].is_object());
  EXPECT_EQ(sm["mapped_grid"]["axes"][2]["name"], "dtheta2");
  EXPECT_EQ(sm["mapped_grid"]["axes"][2]["cells"], 5);
  r = run(kArc + "--range1 0.05 0.75 --range2 -3.5 -0.5 --cells 10 --method cell --depth 0 --out proj.csv --no-png");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(slurp(dir_ / "proj.meta.json"))["mapped_grid"].is_null());

  r = run(kArc + "--dir1 1,0,0 --dir2 0,1,1 --range1 -0.1 0.1 --range2 -0.3 0.3 --cells 8 --out plane.csv --no-png");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto p = test::read_csv(dir_ / "plane.csv");
  EXPECT_EQ(p.header[5], "u1");
  EXPECT_EQ(p.header[6], "u2");
  EXPECT_NEAR(p.num(0, "dtheta2") - 1.7518529674884624, p.num(0, "u2"), 1e-12);
  EXPECT_FALSE(fs::exists(dir_ / "plane.png"));
}

TEST_F(BasinCli, BadInputIsOneLineAndExitTwoAndWritesNothing) {
  const std::string base = kSimplest + "--cells 4 ";
  expect_bad_input(base + "--range1 0.3 0.1", "--range1");
  expect_bad_input(base + "--range1 0.2 0.2", "empty");
  expect_bad_input(kSimplest + "--cells 0", "--cells");
  expect_bad_input(kSimplest + "--cells 4,4,4", "--cells");
  expect_bad_input(base + "--axes theta,omega", "not a section coordinate");
  expect_bad_input(base + "--axes theta,theta", "twice");
  expect_bad_input(base + "--axes theta,dtheta --dir1 1,0", "exclude");
  expect_bad_input(base + "--dir1 1,0,0 --range1 -1 1", "--dir1");
  expect_bad_input(base + "--dir1 1,0", "--range1");
  expect_bad_input(base + "--dir1 1,1 --dir2 2,2 --range1 -1 1 --range2 -1 1", "linearly independent");
  expect_bad_input(base + "--method monte-carlo", "--method");
  expect_bad_input(base + "--method cell --resume", "--resume");
  expect_bad_input(base + "--steps 0", "--steps");
  expect_bad_input(base + "--convergence-tol 0", "--convergence-tol");
  expect_bad_input(base + "--samples 0 --method gcm", "--samples");
  expect_bad_input(base + "--resume", "no checkpoint");
  expect_bad_input(base + "--out /dev/null/b.csv", "/dev/null");  // a file where a folder must be
  expect_bad_input(base + "--controller torque:1", "actuator");
  expect_bad_input(base + "--range3 0 1", "--range3");
  expect_bad_input(base + "--span1 0.1 --range1 0 1", "exclude");
  expect_bad_input(base + "--span2 0", "--span2");
  expect_bad_input(base + "--method cell --depth 2", "--depth");
  expect_bad_input(kArc + "--axes theta1,dtheta1,dtheta2 --cells 4 --png box.png", "--png");
  expect_bad_input("basin --model simplest --init 0.2,-0.2 --cells 4", "--slope");
  expect_bad_input("basin-sweep --model simplest --slope-min 0.01 --slope-max 0.009 --slopes 2 --cells 4", "--slope-max");
  expect_bad_input("basin-sweep --model simplest --slope-min 0.01 --slope-max 0.02 --slopes 2 --cells 4 --axes x", "--axes");
  expect_bad_input("basin-sweep --model simplest --slope-min 0.01 --slope-max 0.02 --slopes 0 --cells 4", "--slopes");
}

// Two runs on one output at once: the second is refused before any work and the first goes on.
// The first is held (SIGSTOP) once its partial file is there, so that it is still running when
// the second starts however fast the machine maps (its 20,000 cells take 0.3 s on one core).
TEST_F(BasinCli, ASecondRunOnTheSameOutputIsRefusedWhileTheFirstRuns) {
  const std::string args = kArc + "--range1 0.05 0.75 --range2 -3.5 -0.5 --cells 100,200 --threads 1 --no-png --out b.csv";
  const pid_t pid = spawn(args);
  ASSERT_GT(pid, 0);
  const fs::path partial = dir_ / "b.csv.partial";
  ASSERT_TRUE(wait_until([&] { return fs::exists(partial); }));
  ::kill(pid, SIGSTOP);
  const CliRun second = run(kArc + "--cells 8 --no-png --out b.csv");
  EXPECT_EQ(second.code, 2) << second.err;
  EXPECT_EQ(std::count(second.err.begin(), second.err.end(), '\n'), 1) << second.err;
  EXPECT_NE(second.err.find("another saunter run"), std::string::npos) << second.err;
  ::kill(pid, SIGCONT);
  const CliRun first = interrupt(pid);  // it may have finished already on a fast machine
  ASSERT_TRUE(first.code == 130 || first.code == 0) << first.err;
  // Once the first has ended, the output is free again.
  const CliRun third = run(args + (first.code == 130 ? " --resume" : ""));
  EXPECT_EQ(third.code, 0) << third.err;
}

// Every output is locked, not only --out: a second run writing the first one's attractor file is
// refused; and with TMPDIR naming a missing folder the lock is still taken (in /tmp), so a second
// --resume on a live output is refused too.
TEST_F(BasinCli, ASecondRunOnAnyOutputOfALiveRunIsRefusedEvenWithAMissingTmpdir) {
  const std::string args = kArc + "--range1 0.05 0.75 --range2 -3.5 -0.5 --cells 150,300 --threads 1 --no-png";
  ::setenv("TMPDIR", (dir_ / "no-such-folder").c_str(), 1);
  const pid_t pid = spawn(args + " --out b.csv --attractors shared.csv");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_until([&] { return fs::exists(dir_ / "b.csv.partial"); }));
  ::kill(pid, SIGSTOP);  // held while the others try, as above
  const CliRun attractors = run(kArc + "--cells 8 --no-png --out c.csv --attractors shared.csv");
  const CliRun resumed = run(args + " --out b.csv --attractors shared.csv --resume");
  ::unsetenv("TMPDIR");
  const CliRun other_env = run(args + " --out b.csv --attractors shared.csv --resume");
  ::kill(pid, SIGCONT);
  const CliRun first = interrupt(pid);
  ASSERT_TRUE(first.code == 130 || first.code == 0) << first.err;
  for (const CliRun* r : {&attractors, &resumed, &other_env}) {
    EXPECT_EQ(r->code, 2) << r->err;
    EXPECT_EQ(std::count(r->err.begin(), r->err.end(), '\n'), 1) << r->err;
    EXPECT_NE(r->err.find("another saunter run"), std::string::npos) << r->err;
  }
  EXPECT_NE(attractors.err.find("--attractors"), std::string::npos) << attractors.err;
  EXPECT_FALSE(fs::exists(dir_ / "c.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "no-such-folder"));
}

// The memory check names --cells as the user typed it, and the count of cells it makes.
TEST_F(BasinCli, TheMemoryCheckNamesTheCellsTheUserTyped) {
  ::setenv("SAUNTER_MEMORY_LIMIT", "1000000", 1);
  const CliRun r = run(kArc + "--cells 300 --no-png --out b.csv");
  ::unsetenv("SAUNTER_MEMORY_LIMIT");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--cells 300: the map's 90000 cells would take about"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(BasinCli, CtrlCKeepsTheFinishedRowsAndResumeCompletesThemIdentically) {
  const std::string args = kArc + "--range1 0.05 0.75 --range2 -3.5 -0.5 --cells 60,120 --threads 2 --no-png";
  const CliRun ref = run(args + " --out ref.csv");
  ASSERT_EQ(ref.code, 0) << ref.err;

  const pid_t pid = spawn(args + " --out b.csv");
  ASSERT_GT(pid, 0);
  const fs::path partial = dir_ / "b.csv.partial";
  wait_until([&] { return fs::exists(partial) && count_lines(partial) >= 1 + 4 * 60; });
  const CliRun sigint = interrupt(pid);
  const std::string& err = sigint.err;
  ASSERT_EQ(sigint.code, 130) << err;
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "b.csv"));
  ASSERT_TRUE(fs::exists(partial));
  ASSERT_TRUE(fs::exists(dir_ / "b.csv.partial.meta.json"));
  ASSERT_TRUE(fs::exists(dir_ / "b.csv.partial.attractors"));
  const long kept_rows = (count_lines(partial) - 1) / 60;
  EXPECT_GE(kept_rows, 4);
  EXPECT_LT(kept_rows, 120);

  // Without --resume the checkpoint is not overwritten; with other parameters it is not used.
  const std::string before = slurp(partial);
  CliRun r = run(args + " --out b.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  r = run(args + " --steps 40 --out b.csv --resume");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("follow"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(partial), before);

  r = run(args + " --out b.csv --resume --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["resumed_rows"].get<long>(), kept_rows);
  EXPECT_EQ(slurp(dir_ / "b.csv"), slurp(dir_ / "ref.csv"));
  EXPECT_FALSE(fs::exists(partial));
  EXPECT_FALSE(fs::exists(dir_ / "b.csv.partial.attractors"));
  EXPECT_FALSE(fs::exists(dir_ / "b.csv.partial.meta.json"));
  // The attractor tables agree (to the polishing accuracy: Newton may start from another cell).
  const auto a = test::read_csv(dir_ / "b_attractors.csv"), b = test::read_csv(dir_ / "ref_attractors.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_NEAR(a.num(i, "theta1"), b.num(i, "theta1"), 1e-9);
    EXPECT_EQ(a.num(i, "cells"), b.num(i, "cells"));
  }
}

TEST_F(BasinCli, SweepWritesFractionsPerSlope) {
  const CliRun r = run("basin-sweep --model simplest --init 0.2,-0.2 --span1 0.03 --span2 0.03 --cells 20 "
                       "--slope-min 0.009 --slope-max 0.012 --slopes 3 --method cell --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["per_slope"].size(), 3u);
  EXPECT_EQ(j["per_slope"][0]["cells"], 400);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(j["per_slope"][i]["attractors"].size(), 1u) << i;
  EXPECT_EQ(j["per_slope"][2]["attractors"][0]["branch"], 1);
  const auto t = test::read_csv(dir_ / "basin_sweep.csv");
  EXPECT_EQ(t.rows.size(), 15u);
  EXPECT_EQ(t.header[1], "outcome");
  const auto meta = nlohmann::json::parse(slurp(dir_ / "basin_sweep.meta.json"));
  EXPECT_EQ(meta["command"], "basin-sweep");
  EXPECT_EQ(meta["fraction_of"], "area of the 2-D slice");
  EXPECT_FALSE(fs::exists(dir_ / "basin_sweep.csv.partial"));
}

// ---- rough terrain ----------------------------------------------------------------------------

const std::string kRough = kArc + "--range1 0.25 0.55 --range2 -2.2 -1.0 --terrain normal:sd=0.01 ";

TEST_F(BasinCli, RoughTerrainLabelsCellsBySurvivalAndSaysSoEverywhere) {
  CliRun r = run(kRough + "--terrain-seed 5 --cells 12 --steps 40 --out r.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["labelling"]["by"], "survival");
  EXPECT_EQ(j["labelling"]["steps"], 40);
  EXPECT_EQ(j["terrain"]["spec"], "normal:sd=0.01");
  EXPECT_EQ(j["terrain"]["seed"], 5);
  EXPECT_EQ(j["terrain"]["preview"], "step");
  EXPECT_EQ(j["counts"]["converged"], 0);
  EXPECT_TRUE(j["attractors"].empty());
  const long walking = j["counts"]["walking"], fell = j["counts"]["fell"];
  EXPECT_GT(walking, 0);
  EXPECT_GT(fell, 0);
  EXPECT_EQ(walking + fell + j["counts"]["invalid"].get<long>(), 144);

  // The CSV's labels are the counts; a fall has its step and reason, a walk neither.
  const auto cells = test::read_csv(dir_ / "r.csv");
  ASSERT_EQ(cells.rows.size(), 144u);
  long w = 0, f = 0;
  for (std::size_t i = 0; i < cells.rows.size(); ++i) {
    const std::string& label = cells.text(i, "label");
    ASSERT_TRUE(label == "walking" || label == "fell") << label;
    EXPECT_EQ(cells.text(i, "attractor"), "");
    EXPECT_EQ(cells.text(i, "steps_to_converge"), "");
    EXPECT_EQ(cells.text(i, "steps_to_fall") == "", label == "walking") << i;
    w += label == "walking";
    f += label == "fell";
  }
  EXPECT_EQ(w, walking);
  EXPECT_EQ(f, fell);
  EXPECT_EQ(test::read_csv(dir_ / "r_attractors.csv").rows.size(), 0u);
  for (const char* m : {"r.meta.json", "r_attractors.meta.json"}) {
    const auto meta = nlohmann::json::parse(slurp(dir_ / m));
    EXPECT_EQ(meta["terrain"], j["terrain"]) << m;
    EXPECT_EQ(meta["labelling"], j["labelling"]) << m;
    EXPECT_EQ(meta["counts"], j["counts"]) << m;
  }
  EXPECT_TRUE(fs::exists(dir_ / "r.png"));

  r = run(kRough + "--terrain-seed 5 --cells 12 --steps 40 --out t.csv --no-png");  // the report says which labels
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("terrain normal:sd=0.01 (seed 5, preview step): cells labelled by survival"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  walking " + std::to_string(walking) + " "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("converged"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_ / "t.csv"), slurp(dir_ / "r.csv"));

  // Another seed is other ground.
  r = run(kRough + "--cells 12 --steps 40 --terrain-seed 6 --out s.csv --no-png");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir_ / "s.csv"), slurp(dir_ / "r.csv"));
}

TEST_F(BasinCli, ACellsLabelIsWhatSimulateGivesOnItsStream) {
  // simulate walks stream 0: the first cell of a map (cell 0) meets the same ground. One grid whose
  // first cell is the gait (it walks every step), rougher ground where it falls on the way.
  for (const std::string ground : {"normal:sd=0.01", "normal:sd=0.04"}) {
    const std::string args = kArc + "--span1 0.01 --span2 0.01 --cells 1 --steps 60 --lanes 1 --no-png --terrain " +
                             ground + " --terrain-seed 3 --out b.csv";
    CliRun r = run(args);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto cells = test::read_csv(dir_ / "b.csv");
    ASSERT_EQ(cells.rows.size(), 1u);
    const std::string init = cells.text(0, "theta1") + "," + cells.text(0, "dtheta1") + "," + cells.text(0, "dtheta2");
    r = run("simulate --model arc-foot --slope 0.078 --steps 60 --init " + init + " --terrain " + ground +
            " --terrain-seed 3 --out s.csv --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto sim = nlohmann::json::parse(r.out);
    const bool fell = sim["status"] == "fell";
    EXPECT_EQ(cells.text(0, "label"), fell ? "fell" : "walking") << ground;
    if (fell) {
      EXPECT_EQ(cells.num(0, "steps_to_fall"), sim["fall_step"].get<double>()) << ground;
      EXPECT_EQ(cells.text(0, "fall_reason"), sim["fall_reason"].get<std::string>()) << ground;
    }
    EXPECT_EQ(fell, ground == "normal:sd=0.04") << "the grounds were chosen for one walk and one fall";
  }
}

TEST_F(BasinCli, FlatTerrainIsTheMapOfBeforeAndCellMappingsRefuseRoughGround) {
  const std::string base = kArc + "--range1 0.25 0.55 --range2 -2.2 -1.0 --cells 8 --steps 30 --no-png ";
  CliRun r = run(base + "--out a.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(base + "--terrain flat --terrain-seed 9 --preview none --out b.csv --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "a.csv"), slurp(dir_ / "b.csv"));
  EXPECT_FALSE(nlohmann::json::parse(r.out).contains("labelling"));
  EXPECT_FALSE(nlohmann::json::parse(slurp(dir_ / "b.meta.json")).contains("terrain"));
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  for (const char* method : {"cell", "gcm"})
    expect_bad_input(base + "--method " + method + " --terrain normal:sd=0.01", "--terrain normal:sd=0.01: --method " +
                                                                                  std::string(method));
  expect_bad_input(base + "--terrain normal:sd=-1", "--terrain");
  expect_bad_input(base + "--terrain normal:sd=0.01 --preview ahead", "--preview");
}

TEST_F(BasinCli, ARoughMapResumesOnlyOnTheSameGround) {
  const std::string args = kArc + "--range1 0.05 0.75 --range2 -3.5 -0.5 --terrain normal:sd=0.01 --cells 60,120 "
                                  "--steps 200 --threads 2 --no-png";
  const CliRun ref = run(args + " --out ref.csv");
  ASSERT_EQ(ref.code, 0) << ref.err;
  const pid_t pid = spawn(args + " --out b.csv");
  ASSERT_GT(pid, 0);
  const fs::path partial = dir_ / "b.csv.partial";
  wait_until([&] { return fs::exists(partial) && count_lines(partial) >= 1 + 4 * 60; });
  const CliRun sigint = interrupt(pid);
  if (sigint.code == 0) GTEST_SKIP() << "the map finished before it could be interrupted";
  ASSERT_EQ(sigint.code, 130) << sigint.err;
  const std::string before = slurp(partial);
  for (const std::string other : {"--terrain normal:sd=0.02", "--terrain-seed 6", "--preview none", "--terrain flat"}) {
    std::string changed = args;
    if (other.rfind("--terrain ", 0) == 0) changed.replace(changed.find("--terrain normal:sd=0.01"), 24, other);
    else changed += " " + other;
    const CliRun r = run(changed + " --out b.csv --resume");
    EXPECT_EQ(r.code, 2) << other << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("different parameters"), std::string::npos) << other << ": " << r.err;
    EXPECT_EQ(slurp(partial), before) << other;
  }
  const CliRun r = run(args + " --out b.csv --resume --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["resumed_rows"].get<long>(), 0);
  EXPECT_EQ(slurp(dir_ / "b.csv"), slurp(dir_ / "ref.csv"));
}

}  // namespace
}  // namespace saunter

namespace saunter {
namespace {

using BasinLanesCli = test::Cli;

TEST_F(BasinLanesCli, LanesFlagIsValidatedAndAgreesWithTheScalarMap) {
  const std::string arc =
      "basin --model arc-foot --slope 0.078 --init 0.39946283421933887,-1.6331256938020737,1.7518529674884624 "
      "--range1 0.25 0.55 --range2 -2.2 -1.0 --cells 20 --steps 30 --no-png ";
  test::CliRun r = run(arc + "--lanes 3");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--lanes 3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 (the scalar path)"), std::string::npos) << r.err;
  r = run(arc + "--lanes 1 --out scalar.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(arc + "--lanes 0 --out lanes.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  // Each cell's row without steps_to_converge (column 8), which may differ by one where a state
  // lies on the convergence tolerance.
  auto rows = [&](const char* name) {
    std::istringstream in(test::slurp(dir_ / name));
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) {
      std::string row;
      int col = 0;
      std::istringstream fields(line);
      for (std::string f; std::getline(fields, f, ','); ++col)
        if (col != 7) row += f + ",";
      out.push_back(row);
    }
    return out;
  };
  const auto a = rows("scalar.csv"), b = rows("lanes.csv");
  ASSERT_EQ(a.size(), 401u);
  ASSERT_EQ(a.size(), b.size());
  long same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a[i] == b[i];
  EXPECT_GE(static_cast<double>(same) / static_cast<double>(a.size()), 0.999);
}

}  // namespace
}  // namespace saunter
