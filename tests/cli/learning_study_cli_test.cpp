// saunter learning-study: runs each preset for each seed, writes the summary and the curves, keeps
// finished runs so the same command resumes, and refuses a directory made with other flags.
#include <algorithm>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

using LearningStudyCli = Cli;

const std::string kStudy =
    "learning-study --presets ddpg apex-2 --seeds 2 --budget 300-updates --warmup 100 --batch 32 --hidden 16 16 "
    "--eval-every 100 --eval-slopes 3 --eval-per-slope 2 --episode-steps 30 --threshold 1.0 ";

TEST_F(LearningStudyCli, WritesSummaryAndCurvesAndResumesFinishedRuns) {
  const CliRun r = run(kStudy + "--out st");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = read_csv(dir_ / "st/summary.csv");
  ASSERT_EQ(summary.header,
            (std::vector<std::string>{"preset", "seed", "reached", "time_to_threshold", "updates_to_threshold",
                                      "steps_to_threshold", "best_validation_success", "best_evaluation_success",
                                      "final_validation_success", "final_evaluation_success", "wall_time", "updates",
                                      "env_steps", "paper_hours"}));
  ASSERT_EQ(summary.rows.size(), 4u);  // 2 presets x 2 seeds
  EXPECT_EQ(summary.rows[0][0], "ddpg");
  EXPECT_EQ(summary.rows[3][0], "apex-2");
  EXPECT_EQ(summary.num(3, "seed"), 2.0);
  EXPECT_DOUBLE_EQ(summary.num(0, "paper_hours"), 6.4);  // the paper's hours beside each run
  EXPECT_DOUBLE_EQ(summary.num(2, "paper_hours"), 4.2);
  EXPECT_EQ(summary.num(0, "updates"), 300.0);  // the whole budget: a threshold of 1.0 is not reached here
  const auto curves = read_csv(dir_ / "st/curves.csv");
  EXPECT_EQ(curves.rows.size(), 4u * 3u);  // evaluations at 100, 200, 300 updates
  EXPECT_TRUE(fs::exists(dir_ / "st/summary.meta.json"));
  EXPECT_TRUE(fs::exists(dir_ / "st/runs/apex-2-seed2.policy.json"));
  EXPECT_NE(r.out.find("paper [h]"), std::string::npos);
  // The statistics over seeds: a threshold of 1.0 is never reached, so every time is censored, and
  // P(apex-2 faster) is 1/2 exactly (all ties): not separable by any seed count.
  const auto stats = read_csv(dir_ / "st/statistics.csv");
  ASSERT_EQ(stats.header, (std::vector<std::string>{"preset", "measure", "statistic", "runs", "reached", "estimate",
                                                     "lo", "hi"}));
  ASSERT_EQ(stats.rows.size(), 8u);  // 2 presets x 4 measures
  EXPECT_EQ(stats.rows[0][1], "updates_to_threshold");
  EXPECT_EQ(stats.rows[0][2], "iqm");
  EXPECT_EQ(stats.rows[0][5], "inf");
  const auto cmp = read_csv(dir_ / "st/comparisons.csv");
  ASSERT_EQ(cmp.rows.size(), 4u);  // apex-2 against ddpg on 4 measures
  EXPECT_EQ(cmp.rows[0][0], "apex-2");
  EXPECT_EQ(cmp.rows[0][1], "ddpg");
  EXPECT_EQ(cmp.num(0, "p_improvement"), 0.5);
  EXPECT_EQ(cmp.rows[0][7], "not separable");
  EXPECT_EQ(cmp.rows[0][8], "inf");
  EXPECT_NE(r.out.find("iqm [95%]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("censored"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no difference seen"), std::string::npos) << r.out;

  // The same command again keeps every finished run and writes the same summary.
  const CliRun again = run(kStudy + "--out st");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("done before, kept"), std::string::npos);
  EXPECT_EQ(read_csv(dir_ / "st/summary.csv").rows, summary.rows);

  // Other flags in the same directory are refused.
  const CliRun other = run(kStudy + "--gamma 0.9 --out st");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("other flags"), std::string::npos) << other.err;

  // So is another budget: the summary's meta.json would otherwise misstate what was run.
  std::string longer = kStudy;
  longer.replace(longer.find("300-updates"), 11, "400-updates");
  const CliRun budget = run(longer + "--out st");
  EXPECT_EQ(budget.code, 2) << budget.err;
  EXPECT_NE(budget.err.find("other flags"), std::string::npos) << budget.err;
}

// On rough ground: the runs train and are scored on the terrain, which the runs' identity and the
// training record hold, so a study on other ground is not the same study.
TEST_F(LearningStudyCli, TrainsOnRoughGroundAndTheTerrainIsPartOfTheRunsIdentity) {
  const std::string study = "learning-study --presets ddpg --seeds 1 --budget 200-updates --warmup 100 --batch 32 "
                            "--hidden 16 16 --eval-every 100 --eval-slopes 3 --eval-per-slope 2 --episode-steps 30 "
                            "--threshold 1.0 --terrain normal:sd=0.01 --no-intervals ";
  const CliRun r = run(study + "--out st");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rec = nlohmann::json::parse(slurp(dir_ / "st/runs/ddpg-seed1.json"));
  EXPECT_NE(rec["identity"].get<std::string>().find("normal:sd=0.01"), std::string::npos) << rec["identity"];
  const auto policy = nlohmann::json::parse(slurp(dir_ / "st/runs/ddpg-seed1.policy.json"));
  EXPECT_EQ(policy["training"]["terrain"]["spec"], "normal:sd=0.01");
  const CliRun other = run(study + "--terrain-seed 2 --out st");
  EXPECT_EQ(other.code, 2) << other.err;
  EXPECT_NE(other.err.find("other flags"), std::string::npos) << other.err;
  const CliRun flat = run("learning-study --presets ddpg --seeds 1 --no-intervals --budget 200-updates --warmup 100 --batch 32 "
                          "--hidden 16 16 --eval-every 100 --eval-slopes 3 --eval-per-slope 2 --episode-steps 30 "
                          "--threshold 1.0 --out st");
  EXPECT_EQ(flat.code, 2) << flat.err;
}

// --task rough before or after the flags it sets: those given beside it win. The final policy's MFPT
// is the metastability job's on the same policy, slope, roughness and walks (one evaluation, at the
// end, so the run's policy file is the final policy).
TEST_F(LearningStudyCli, TheRoughTaskScoresTheFinalPolicysMfptAsTheMetastabilityJobDoes) {
  const std::string study = "learning-study --presets ddpg --seeds 1 --budget 200-updates --warmup 100 --batch 32 "
                            "--hidden 16 16 --eval-every 200 --eval-slopes 3 --eval-per-slope 2 --episode-steps 30 "
                            "--no-intervals --mfpt-walks 20 --mfpt-steps 300 ";
  const CliRun r = run(study + "--threshold 1.0 --perturbation 0.3 --task rough --out st");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto meta = nlohmann::json::parse(slurp(dir_ / "st/summary.meta.json"))["parameters"];
  EXPECT_EQ(meta["threshold"], 1.0);
  EXPECT_EQ(meta["training"]["perturbation"], 0.3);
  EXPECT_EQ(meta["training"]["task"], "rough");
  EXPECT_EQ(meta["training"]["terrain"]["spec"], "normal:sd=0.05");
  EXPECT_EQ(meta["final_mfpt"]["slope"], 0.125);  // three quarters up 0.02 .. 0.16
  const CsvTable summary = read_csv(dir_ / "st/summary.csv");
  ASSERT_EQ(summary.rows.size(), 1u);
  const double mfpt = summary.num(0, "final_mfpt");
  EXPECT_LE(summary.num(0, "final_mfpt_lo"), mfpt);
  EXPECT_GE(summary.num(0, "final_mfpt_hi"), mfpt);

  const CliRun m = run("metastability --controller policy:st/runs/ddpg-seed1.policy.json --slope 0.125 --sd 0.05 "
                       "--method mc --walks 20 --max-steps 300 --out m.csv");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(read_csv(dir_ / "m.csv").num(0, "mfpt"), mfpt);

  // The task alone: its own threshold and perturbation.
  const CliRun alone = run(study + "--task rough --out st2");
  ASSERT_EQ(alone.code, 0) << alone.err;
  const auto p2 = nlohmann::json::parse(slurp(dir_ / "st2/summary.meta.json"))["parameters"];
  EXPECT_EQ(p2["threshold"], 0.8);
  EXPECT_EQ(p2["training"]["perturbation"], 0.2);
}

// A table without the columns that hold wall times.
std::vector<std::vector<std::string>> without_columns(const CsvTable& t, const std::vector<std::string>& drop) {
  std::vector<std::size_t> keep;
  for (std::size_t c = 0; c < t.header.size(); ++c)
    if (std::find(drop.begin(), drop.end(), t.header[c]) == drop.end()) keep.push_back(c);
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : t.rows) {
    rows.emplace_back();
    for (std::size_t c : keep) rows.back().push_back(r[c]);
  }
  return rows;
}

TEST_F(LearningStudyCli, AnInterruptedStudyResumesToTheSameResultsAndRefusesAnEditedRunRecord) {
  // DDPG runs are deterministic for a seed (threaded Ape-X runs are not: their results would differ
  // between two uninterrupted studies too).
  std::string study = kStudy;
  study.replace(study.find("--presets ddpg apex-2"), 21, "--presets ddpg");
  const CliRun whole = run(study + "--out ref");
  ASSERT_EQ(whole.code, 0) << whole.err;
  const std::vector<std::string> wall = {"wall_time", "time_to_threshold"};
  const auto ref_summary = without_columns(read_csv(dir_ / "ref/summary.csv"), wall);
  const auto ref_curves = without_columns(read_csv(dir_ / "ref/curves.csv"), wall);

  // Stopped during its second run (the first is finished and kept), then the same command again.
  const pid_t pid = spawn(study + "--out st");
  ASSERT_GT(pid, 0);
  wait_until([&] { return fs::exists(dir_ / "st/runs/ddpg-seed1.json"); });
  const CliRun stopped = interrupt(pid);
  if (stopped.code != 0) {  // a loaded machine may let it finish first
    ASSERT_EQ(stopped.code, 130) << stopped.err;
    const CliRun resumed = run(study + "--out st");
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("done before, kept"), std::string::npos) << resumed.err;
  }
  EXPECT_EQ(without_columns(read_csv(dir_ / "st/summary.csv"), wall), ref_summary);
  EXPECT_EQ(without_columns(read_csv(dir_ / "st/curves.csv"), wall), ref_curves);

  // A finished run's record edited by hand (its best success raised) is refused, not reported.
  const fs::path record = dir_ / "st/runs/ddpg-seed1.json";
  std::string text = slurp(record);
  const std::size_t at = text.find("\"best_validation_success\": ");
  ASSERT_NE(at, std::string::npos) << text.substr(0, 200);
  const std::size_t value = at + std::string("\"best_validation_success\": ").size();
  text = text.substr(0, value) + "1" + text.substr(value);
  { std::ofstream(record, std::ios::trunc) << text; }
  const std::string summary_before = slurp(dir_ / "st/summary.csv");
  const CliRun edited = run(study + "--out st");
  EXPECT_EQ(edited.code, 2) << edited.err;
  EXPECT_EQ(std::count(edited.err.begin(), edited.err.end(), '\n'), 1) << edited.err;
  EXPECT_NE(edited.err.find("ddpg-seed1.json"), std::string::npos) << edited.err;
  EXPECT_NE(edited.err.find("checksum"), std::string::npos) << edited.err;
  EXPECT_EQ(slurp(dir_ / "st/summary.csv"), summary_before);
}

TEST_F(LearningStudyCli, LockstepStudiesAgreeOnEverythingButWallTime) {
  // DDPG refuses --lockstep in train (it always runs so); the study applies it to the Ape-X runs.
  const CliRun a = run(kStudy + "--lockstep --out a");
  ASSERT_EQ(a.code, 0) << a.err;
  const CliRun b = run(kStudy + "--lockstep --out b");
  ASSERT_EQ(b.code, 0) << b.err;
  const auto sa = read_csv(dir_ / "a/summary.csv"), sb = read_csv(dir_ / "b/summary.csv");
  ASSERT_EQ(sa.rows.size(), 4u);
  ASSERT_EQ(sb.rows.size(), 4u);
  for (std::size_t i = 0; i < sa.rows.size(); ++i)
    for (const char* c : {"updates", "env_steps", "best_validation_success", "best_evaluation_success",
                          "final_validation_success", "final_evaluation_success"})
      EXPECT_EQ(sa.num(i, c), sb.num(i, c)) << "row " << i << " " << c;
  // The Ape-X run's policy records how it was trained.
  const std::string policy = slurp(dir_ / "a/runs/apex-2-seed1.policy.json");
  EXPECT_NE(policy.find("\"lockstep\": true"), std::string::npos) << policy.substr(0, 2000);
}

TEST_F(LearningStudyCli, BadFlagsAreOneLineErrors) {
  expect_bad_input(kStudy + "--presets apex-5 --out st", "--presets");
  expect_bad_input(kStudy + "--seeds 0 --out st", "--seeds");
  expect_bad_input(kStudy + "--threshold 1.5 --out st", "--threshold");
  expect_bad_input(kStudy + "--threshold 0 --out st", "--threshold");
  // Intervals (the default) need two seeds; --no-intervals allows one.
  expect_bad_input(kStudy + "--seeds 1 --out st", "--seeds");
  expect_bad_input(kStudy + "--bootstrap 999 --out st", "--bootstrap");
  expect_bad_input(kStudy + "--statistic mean --out st", "--statistic");
  expect_bad_input(kStudy + "--task medium --out st", "--task");
  expect_bad_input(kStudy + "--task rough --mfpt-slope 0.3 --out st", "--mfpt-slope");
  expect_bad_input(kStudy + "--task rough --mfpt-walks -1 --out st", "--mfpt-walks");
  // Two named allocations in one word: the message says how to give several.
  const CliRun comma = run(kStudy + "--presets ddpg,apex-2 --out st");
  EXPECT_EQ(comma.code, 2);
  EXPECT_NE(comma.err.find("separate words"), std::string::npos) << comma.err;
}

}  // namespace
}  // namespace saunter::test
