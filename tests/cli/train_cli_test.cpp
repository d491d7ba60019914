// saunter train end to end with a tiny budget: the policy file (which saunter evaluate accepts),
// the learning curve and its meta.json, Ape-X in lock-step, --resume, bad input, and Ctrl-C.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "saunter/control/policy_network.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::slurp;

class TrainCli : public test::Cli {};

// Everything small: 8 evaluation cases (Table 3 a and b, 3 slopes x 2), 30-step episodes.
const std::string kTiny =
    "train --warmup 100 --batch 32 --hidden 16 16 --eval-every 100 --eval-slopes 3 --eval-per-slope 2 "
    "--episode-steps 30 --replay-capacity 5000 ";

const std::vector<std::string> kCurveHeader = {"wall_time",      "env_steps",   "updates",      "episodes",
                                               "mean_return",    "fall_rate",   "success_rate", "walked_rate",
                                               "converged_rate", "critic_loss", "mean_q",       "actor_grad_norm",
                                               "critic_grad_norm", "mean_abs_td", "param_sigma"};

// The curve's rows without the wall time (the only column that differs between equal runs).
std::vector<std::vector<std::string>> without_wall_time(const test::CsvTable& t) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : t.rows) rows.emplace_back(r.begin() + 1, r.end());
  return rows;
}

TEST_F(TrainCli, DdpgWritesAPolicyEvaluateAcceptsACurveAndItsMeta) {
  const CliRun r = run(kTiny + "--budget 300-updates --out p.json --log c.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("trained ddpg (seed 1): update budget spent after 300 updates"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("selected on the validation set"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("on the 8 evaluation cases success"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("final policy (300 updates)"), std::string::npos) << r.out;
  // The policy's record keeps the selection score and the evaluation score apart.
  const auto policy = nlohmann::json::parse(slurp(dir_ / "p.json"));
  EXPECT_EQ(policy["training"]["selected_by"], "validation set (seed 2)");
  EXPECT_TRUE(policy["training"]["validation"].contains("success_rate"));
  EXPECT_TRUE(policy["training"]["evaluation"].contains("success_rate"));
  EXPECT_EQ(policy["training"]["final"]["updates"], 300);

  const auto meta = nlohmann::json::parse(slurp(dir_ / "c.meta.json"));
  const double n_step = meta["parameters"]["n_step"].get<double>();
  const auto csv = test::read_csv(dir_ / "c.csv");
  EXPECT_EQ(csv.header, kCurveHeader);
  ASSERT_EQ(csv.rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(csv.num(i, "updates"), 100.0 * static_cast<double>(i + 1));
    // DDPG: one update per inserted transition after the warm-up; up to n - 1 steps are pending.
    EXPECT_GE(csv.num(i, "env_steps"), 99.0 + 100.0 * static_cast<double>(i + 1));
    EXPECT_LE(csv.num(i, "env_steps"), 99.0 + 100.0 * static_cast<double>(i + 1) + n_step - 1.0);
    EXPECT_GE(csv.num(i, "success_rate"), 0.0);
    EXPECT_LE(csv.num(i, "success_rate"), 1.0);
    EXPECT_EQ(csv.num(i, "param_sigma"), 0.0);
    EXPECT_GT(csv.num(i, "actor_grad_norm"), 0.0);
    EXPECT_GT(csv.num(i, "critic_grad_norm"), 0.0);
    EXPECT_GT(csv.num(i, "mean_abs_td"), 0.0);
  }
  EXPECT_GT(csv.num(2, "episodes"), 0.0);
  EXPECT_EQ(meta["seed"], 1);
  EXPECT_EQ(meta["evaluation_cases"], 8);
  EXPECT_EQ(meta["parameters"]["algo"], "ddpg");
  EXPECT_EQ(meta["parameters"]["batch"], 32);
  EXPECT_EQ(meta["parameters"]["hidden"], (std::vector<int>{16, 16}));
  EXPECT_EQ(meta["parameters"]["units"].size(), 1u);
  EXPECT_EQ(meta["parameters"]["units"][0]["noise"], "ou");
  EXPECT_TRUE(fs::exists(dir_ / "p.json.ckpt"));  // the default checkpoint, written at the end

  const PolicyNetwork p = PolicyNetwork::load(dir_ / "p.json");
  EXPECT_EQ(p.model, "arc-foot");
  EXPECT_EQ(p.inputs, (std::vector<std::string>{"theta1", "dtheta1", "dtheta2", "slope"}));
  EXPECT_EQ(p.layers.size(), 3u);
  EXPECT_EQ(p.u_max, 0.5);
  EXPECT_EQ(p.training["stop_reason"], "update budget spent");
  EXPECT_EQ(p.training["env_steps"].get<double>(), csv.num(2, "env_steps"));
  const long best = p.training["updates"].get<long>();
  EXPECT_TRUE(best == 100 || best == 200 || best == 300) << best;
  EXPECT_EQ(p.training["parameters"], meta["parameters"]);

  const CliRun e = run("evaluate p.json --slopes 2 --slope-min 0.06 --slope-max 0.1 --per-slope 2 --steps 30 "
                       "--window 5 --json --out e.csv");
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["controller"], "policy:p.json");
  EXPECT_EQ(j["summary"]["cases"], 6);
}

TEST_F(TrainCli, DdpgTakesGaussianNoiseInsteadOfOu) {
  const CliRun r = run(kTiny + "--budget 100-updates --actors gaussian:1 --out g.json --log g.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto meta = nlohmann::json::parse(slurp(dir_ / "g.meta.json"));
  ASSERT_EQ(meta["parameters"]["units"].size(), 1u);
  EXPECT_EQ(meta["parameters"]["units"][0]["noise"], "gaussian");
  EXPECT_EQ(meta["parameters"]["algo"], "ddpg");
}

TEST_F(TrainCli, ExplicitApexSchedulingFlagsAreKeptEvenAtTheDdpgValues) {
  expect_bad_input(kTiny + "--budget 100-updates --unit-batch 4", "--unit-batch");  // ddpg steps once per update
  const CliRun r = run(kTiny + "--budget 100-updates --algo apex --lockstep --actors apex-2 --ratio 1 --unit-batch 1 "
                               "--sync-every 1 --out x.json --log x.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto meta = nlohmann::json::parse(slurp(dir_ / "x.meta.json"));
  EXPECT_EQ(meta["parameters"]["updates_per_insert"], 1.0);
  EXPECT_EQ(meta["parameters"]["unit_batch"], 1);
  EXPECT_EQ(meta["parameters"]["sync_every"], 1);
}

// The learner's diagnostics are those of one batch: with uniform replay every importance weight
// is 1, so the critic loss, the mean squared TD error of the batch, is at least the square of its
// mean |TD error| (Jensen's inequality), and equals it only if every |TD| is the same.
TEST_F(TrainCli, TheCurvesTdDiagnosticsAgreeWithTheCriticLoss) {
  const CliRun r = run(kTiny + "--budget 300-updates --per off --out p.json --log c.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto csv = test::read_csv(dir_ / "c.csv");
  ASSERT_EQ(csv.rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const double td = csv.num(i, "mean_abs_td"), loss = csv.num(i, "critic_loss");
    EXPECT_GT(td, 0.0);
    EXPECT_GE(loss * (1 + 1e-5), td * td) << "row " << i;
    EXPECT_LT(loss, 100.0 * td * td) << "row " << i;  // the same batch: not unrelated numbers
  }
}

TEST_F(TrainCli, ApexLockstepIsRepeatable) {
  const std::string args = kTiny + "--algo apex --lockstep --actors apex-2 --budget 200-updates ";
  const CliRun a = run(args + "--out a.json --log a.csv");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("trained apex (seed 1): update budget spent after 200 updates"), std::string::npos) << a.out;
  const auto meta = nlohmann::json::parse(slurp(dir_ / "a.meta.json"));
  EXPECT_EQ(meta["parameters"]["actors"], "apex-2");
  EXPECT_EQ(meta["parameters"]["lockstep"], true);
  ASSERT_EQ(meta["parameters"]["units"].size(), 2u);
  EXPECT_EQ(meta["parameters"]["units"][0]["noise"], "gaussian");
  EXPECT_EQ(meta["parameters"]["units"][1]["noise"], "ou");
  EXPECT_EQ(meta["parameters"]["updates_per_insert"], 0.25);  // the apex defaults
  EXPECT_EQ(meta["parameters"]["unit_batch"], 16);
  const auto ca = test::read_csv(dir_ / "a.csv");
  EXPECT_EQ(ca.header, kCurveHeader);
  ASSERT_EQ(ca.rows.size(), 2u);
  // 0.25 updates per transition: about 4 transitions per update beyond the warm-up (each unit may
  // hold n - 1 steps that are not transitions yet, and a round of both units may overshoot).
  const double n_step = meta["parameters"]["n_step"].get<double>();
  EXPECT_GE(ca.num(1, "env_steps"), 100.0 + 4.0 * 199.0);
  EXPECT_LE(ca.num(1, "env_steps"), 100.0 + 4.0 * 200.0 + 2.0 * 16.0 + 2.0 * (n_step - 1.0));

  // Lock-step: the same seed gives the same curve and the same policy layers.
  const CliRun b = run(args + "--out b.json --log b.csv");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(without_wall_time(test::read_csv(dir_ / "b.csv")), without_wall_time(ca));
  const auto pa = nlohmann::json::parse(slurp(dir_ / "a.json")), pb = nlohmann::json::parse(slurp(dir_ / "b.json"));
  EXPECT_EQ(pa["layers"], pb["layers"]);
}

TEST_F(TrainCli, ApexThreadedWithParameterNoiseWritesALayerNormPolicy) {
  const CliRun r = run(kTiny + "--algo apex --budget 200-updates --out p.json --log c.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("trained apex (seed 1): update budget spent after 200 updates"), std::string::npos) << r.out;
  const auto meta = nlohmann::json::parse(slurp(dir_ / "c.meta.json"));
  EXPECT_EQ(meta["parameters"]["actors"], "apex-4");  // the default allocation
  EXPECT_EQ(meta["parameters"]["lockstep"], false);
  EXPECT_EQ(meta["parameters"]["actor_layer_norm"], true);  // wanted by the parameter-noise unit
  ASSERT_EQ(meta["parameters"]["units"].size(), 4u);
  EXPECT_EQ(meta["parameters"]["units"][3]["noise"], "parameter");
  const auto csv = test::read_csv(dir_ / "c.csv");
  ASSERT_EQ(csv.rows.size(), 2u);
  EXPECT_EQ(csv.num(1, "updates"), 200.0);
  EXPECT_GT(csv.num(1, "param_sigma"), 0.0);
  const CliRun e = run("evaluate p.json --slopes 2 --slope-min 0.06 --slope-max 0.1 --per-slope 2 --steps 30 "
                       "--window 5 --json --out e.csv");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(nlohmann::json::parse(e.out)["summary"]["cases"], 6);
}

TEST_F(TrainCli, ResumeContinuesTheRun) {
  const std::string args = kTiny + "--out p.json --log c.csv ";
  // Without a checkpoint --resume is refused before anything is written.
  expect_bad_input(args + "--budget 200-updates --resume", "no checkpoint");

  const CliRun first = run(args + "--budget 200-updates");
  ASSERT_EQ(first.code, 0) << first.err;
  ASSERT_TRUE(fs::exists(dir_ / "p.json.ckpt"));
  const auto c1 = test::read_csv(dir_ / "c.csv");
  ASSERT_EQ(c1.rows.size(), 2u);

  // Other flags: the checkpoint is refused, in one line.
  const CliRun other = run(args + "--budget 400-updates --seed 2 --resume");
  EXPECT_EQ(other.code, 2) << other.err;
  EXPECT_EQ(std::count(other.err.begin(), other.err.end(), '\n'), 1) << other.err;
  EXPECT_NE(other.err.find("p.json.ckpt"), std::string::npos) << other.err;

  // A damaged copy (one bit of the actor's weights flipped) is refused in one line naming the file
  // and the section, not resumed.
  std::string bytes = slurp(dir_ / "p.json.ckpt");
  const std::size_t actor = bytes.find("ACTR");
  ASSERT_NE(actor, std::string::npos);
  bytes[actor + 100] = static_cast<char>(bytes[actor + 100] ^ 0x08);
  {
    std::ofstream out(dir_ / "bad.ckpt", std::ios::binary);
    out << bytes;
  }
  const CliRun damaged = run(args + "--budget 400-updates --resume --checkpoint bad.ckpt");
  EXPECT_EQ(damaged.code, 2) << damaged.err;
  EXPECT_EQ(damaged.err, "saunter: error: checkpoint bad.ckpt: section 'ACTR' is corrupt (checksum mismatch)\n");

  const CliRun second = run(args + "--budget 400-updates --resume");
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_NE(second.out.find("after 400 updates"), std::string::npos) << second.out;
  const auto c2 = test::read_csv(dir_ / "c.csv");
  ASSERT_EQ(c2.rows.size(), 4u);
  EXPECT_GT(c2.rows.size(), c1.rows.size());
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(c2.num(i, "updates"), 100.0 * static_cast<double>(i + 1));
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_EQ(std::vector<std::string>(c2.rows[i].begin() + 1, c2.rows[i].end()),
              std::vector<std::string>(c1.rows[i].begin() + 1, c1.rows[i].end()))
        << i;
  EXPECT_GE(c2.num(2, "wall_time"), c2.num(1, "wall_time"));

  // The resumed run is the uninterrupted one (DDPG is lock-step).
  const CliRun whole = run(kTiny + "--out w.json --log w.csv --budget 400-updates");
  ASSERT_EQ(whole.code, 0) << whole.err;
  EXPECT_EQ(without_wall_time(test::read_csv(dir_ / "w.csv")), without_wall_time(c2));
}

// On rough ground (issue 26): the episodes and both evaluation sets walk on the terrain; the run
// is the same for a seed and another for another terrain seed, a resumed run is the uninterrupted
// one, and the terrain is recorded (and is part of the checkpoint's identity).
TEST_F(TrainCli, TrainsOnRoughGroundRepeatablyAndResumesToTheUninterruptedRun) {
  const std::string args = kTiny + "--terrain normal:sd=0.01 ";
  const CliRun a = run(args + "--budget 200-updates --out a.json --log a.csv");
  ASSERT_EQ(a.code, 0) << a.err;
  const auto meta = nlohmann::json::parse(slurp(dir_ / "a.meta.json"));
  ASSERT_TRUE(meta.contains("terrain")) << meta.dump();
  EXPECT_EQ(meta["terrain"]["spec"], "normal:sd=0.01");
  EXPECT_EQ(meta["terrain"]["seed"], 1);
  EXPECT_EQ(meta["terrain"]["preview"], "step");
  EXPECT_EQ(meta["parameters"]["terrain"], meta["terrain"]);
  const auto pa = nlohmann::json::parse(slurp(dir_ / "a.json"));
  EXPECT_EQ(pa["training"]["terrain"], meta["terrain"]);
  const auto ca = without_wall_time(test::read_csv(dir_ / "a.csv"));
  ASSERT_EQ(ca.size(), 2u);

  const CliRun b = run(args + "--budget 200-updates --out b.json --log b.csv");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(without_wall_time(test::read_csv(dir_ / "b.csv")), ca);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "b.json"))["layers"], pa["layers"]);

  const CliRun c = run(args + "--terrain-seed 7 --budget 200-updates --out c.json --log c.csv");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(without_wall_time(test::read_csv(dir_ / "c.csv")), ca);
  const CliRun flat = run(kTiny + "--budget 200-updates --out f.json --log f.csv");
  ASSERT_EQ(flat.code, 0) << flat.err;
  EXPECT_NE(without_wall_time(test::read_csv(dir_ / "f.csv")), ca);
  EXPECT_FALSE(nlohmann::json::parse(slurp(dir_ / "f.meta.json")).contains("terrain"));
  EXPECT_FALSE(nlohmann::json::parse(slurp(dir_ / "f.json"))["training"].contains("terrain"));

  // Half the budget, then resumed: the uninterrupted run; another terrain is another run.
  const CliRun half = run(args + "--budget 100-updates --out r.json --log r.csv");
  ASSERT_EQ(half.code, 0) << half.err;
  const CliRun foreign = run(args + "--terrain-seed 3 --budget 200-updates --out r.json --log r.csv --resume");
  EXPECT_EQ(foreign.code, 2) << foreign.err;
  EXPECT_NE(foreign.err.find("r.json.ckpt"), std::string::npos) << foreign.err;
  const CliRun rest = run(args + "--budget 200-updates --out r.json --log r.csv --resume");
  ASSERT_EQ(rest.code, 0) << rest.err;
  EXPECT_EQ(without_wall_time(test::read_csv(dir_ / "r.csv")), ca);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "r.json"))["layers"], pa["layers"]);
}

// Ape-X in lock-step on rough ground, the units walking together on SIMD lanes: the same for a seed.
TEST_F(TrainCli, ApexLockstepOnRoughGroundIsRepeatable) {
  const std::string args =
      kTiny + "--algo apex --lockstep --actors apex-2 --budget 200-updates --terrain ar1:sd=0.01,rho=0.5 --preview none ";
  const CliRun a = run(args + "--out a.json --log a.csv");
  ASSERT_EQ(a.code, 0) << a.err;
  const CliRun b = run(args + "--out b.json --log b.csv");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(without_wall_time(test::read_csv(dir_ / "b.csv")), without_wall_time(test::read_csv(dir_ / "a.csv")));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "a.meta.json"))["terrain"]["preview"], "none");
}

TEST_F(TrainCli, BadFlagsAreOneLineErrors) {
  expect_bad_input(kTiny + "--budget 10x", "--budget");
  expect_bad_input(kTiny + "--budget 0-updates", "--budget");
  expect_bad_input(kTiny + "--budget 1.5-updates", "--budget");
  expect_bad_input(kTiny + "--budget -5m", "--budget");
  expect_bad_input(kTiny + "--budget updates", "--budget");
  expect_bad_input(kTiny + "--budget ''", "--budget");
  expect_bad_input(kTiny + "--algo apex --actors foo:2", "--actors");
  expect_bad_input(kTiny + "--algo apex --actors gaussian:0", "--actors");
  expect_bad_input(kTiny + "--algo apex --actors apex-5", "--actors");
  expect_bad_input(kTiny + "--actors apex-2", "--actors");  // ddpg has one unit
  expect_bad_input(kTiny + "--actors gaussian:2", "--actors");
  expect_bad_input(kTiny + "--lockstep", "--lockstep");
  expect_bad_input(kTiny + "--per maybe", "--per");
  expect_bad_input(kTiny + "--algo sac", "--algo");
  expect_bad_input(kTiny + "--threads -1", "--threads");
  // Trainer options are checked before the (slow) setup too; kTiny sets --batch and --warmup already.
  expect_bad_input("train --batch 0 --budget 10-updates", "--batch 0: must be in [1, 65536]");
  expect_bad_input("train --warmup 6000 --replay-capacity 5000 --budget 10-updates", "warmup");
  expect_bad_input("train --algo apex --actors gaussian:2 --ratio 0 --budget 10-updates", "updates per insert");
  expect_bad_input(kTiny + "--out ''", "--out");
}

// The policy file without what may differ between equal runs: the wall time.
nlohmann::json policy_without_wall_time(const fs::path& p) {
  nlohmann::json j = nlohmann::json::parse(slurp(p));
  j["training"].erase("wall_time");
  return j;
}

TEST_F(TrainCli, CtrlCExits130WritesThePolicyAndLeavesACheckpoint) {
  const pid_t pid = spawn(kTiny + "--budget 60s --out p.json --log c.csv");
  ASSERT_GT(pid, 0);
  // The first row of the curve so far is written from inside the run, once the SIGINT handler is
  // in place; the curve itself is written with the policy.
  const fs::path curve = dir_ / "c.csv";
  wait_until([&] { return fs::exists(dir_ / "c.csv.partial"); });
  ASSERT_TRUE(fs::exists(dir_ / "c.csv.partial"));
  EXPECT_FALSE(fs::exists(curve));
  const CliRun sigint = interrupt(pid);
  const std::string& err = sigint.err;
  ASSERT_EQ(sigint.code, 130) << err;
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(dir_ / "p.json.ckpt"));
  const PolicyNetwork p = PolicyNetwork::load(dir_ / "p.json");
  EXPECT_EQ(p.training["stop_reason"], "interrupted");
  const auto csv = test::read_csv(curve);
  ASSERT_GE(csv.rows.size(), 1u);  // the rows of the regular evaluations (none at the interruption)
  for (std::size_t i = 0; i < csv.rows.size(); ++i) EXPECT_EQ(csv.num(i, "updates"), 100.0 * static_cast<double>(i + 1));
  EXPECT_TRUE(fs::exists(dir_ / "c.meta.json"));

  // The checkpoint continues the run from where it stopped.
  const long evaluated = static_cast<long>(csv.num(csv.rows.size() - 1, "updates"));
  const CliRun r = run(kTiny + "--budget " + std::to_string(evaluated + 200) + "-updates --out p.json --log c.csv --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto resumed = test::read_csv(curve);
  EXPECT_GT(resumed.rows.size(), csv.rows.size());
  EXPECT_EQ(resumed.num(resumed.rows.size() - 1, "updates"), static_cast<double>(evaluated + 200));
}

// Stopped by Ctrl-C, SIGTERM or kill -9 at several moments, then resumed: the policy and the curve
// are the uninterrupted run's byte for byte (wall time aside), and name the command that began it.
TEST_F(TrainCli, AnInterruptedRunResumesToTheUninterruptedRunBitForBit) {
  const std::string args = kTiny + "--budget 900-updates --checkpoint-every 100 --out p.json --log c.csv";
  const CliRun whole = run(args);
  ASSERT_EQ(whole.code, 0) << whole.err;
  const auto ref_curve = without_wall_time(test::read_csv(dir_ / "c.csv"));
  const nlohmann::json ref_policy = policy_without_wall_time(dir_ / "p.json");
  ASSERT_EQ(ref_curve.size(), 9u);
  EXPECT_EQ(ref_policy["training"]["command_line"], "saunter " + args);

  struct Stop {
    int signal;
    std::size_t after_rows;  // rows of the curve so far (c.csv.partial) before the signal
  };
  for (const Stop stop : {Stop{SIGINT, 2}, Stop{SIGKILL, 3}, Stop{SIGTERM, 6}}) {
    for (const char* f : {"p.json", "p.json.ckpt", "c.csv", "c.meta.json"}) fs::remove(dir_ / f);
    const pid_t pid = spawn(args);
    ASSERT_GT(pid, 0);
    const fs::path live = dir_ / "c.csv.partial";
    wait_until([&] { return fs::exists(live) && test::read_csv(live).rows.size() >= stop.after_rows; });
    const CliRun stopped = interrupt(pid, stop.signal);
    const bool finished = stopped.code == 0;  // a loaded machine may let it finish first: resume then refuses nothing
    if (!finished) {
      EXPECT_EQ(stopped.code, stop.signal == SIGKILL ? -1 : 130) << stopped.err;
      ASSERT_TRUE(fs::exists(dir_ / "p.json.ckpt")) << "signal " << stop.signal;
      const CliRun resumed = run(args + " --resume");
      ASSERT_EQ(resumed.code, 0) << resumed.err;
      const nlohmann::json meta = nlohmann::json::parse(slurp(dir_ / "c.meta.json"));
      EXPECT_EQ(meta["command_line"], "saunter " + args);
      EXPECT_EQ(meta["resumed_by"], "saunter " + args + " --resume");
    }
    EXPECT_EQ(without_wall_time(test::read_csv(dir_ / "c.csv")), ref_curve) << "signal " << stop.signal;
    EXPECT_EQ(policy_without_wall_time(dir_ / "p.json"), ref_policy) << "signal " << stop.signal;
    EXPECT_FALSE(fs::exists(live)) << "the curve so far outlives the run's set";
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path() << " left behind";
  }
}

}  // namespace
}  // namespace saunter
