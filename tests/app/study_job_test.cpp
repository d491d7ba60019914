// The study job on a study smaller than --quick: the report has its sections (and figures when
// gnuplot is installed), every stage has its files, and a second run reuses every stage; a study
// stopped between stages or inside the learning study goes on from there, and reports what a
// study that was never stopped does.
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "saunter/app/progress_sink.hpp"
#include "saunter/app/study_job.hpp"
#include "saunter/app/training_spec.hpp"
#include "saunter/util/format.hpp"
#include "../../app/src/detail/csv_table.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

// Requests a stop once `after` Monte Carlo walks (the metastability job's progress unit) are done.
class StopAfterWalks final : public app::ProgressSink {
 public:
  StopAfterWalks(std::atomic<bool>& stop, long after) : stop_(stop), after_(after) {}
  void begin(long, const std::string& unit, long) override { walks_ = unit == "walks"; }
  void advance(long n) override {
    if (walks_ && (done_ += n) >= after_) stop_ = true;
  }
  void end() override { walks_ = false; }

 private:
  std::atomic<bool>& stop_;
  long after_;
  std::atomic<bool> walks_{false};
  std::atomic<long> done_{0};
};

// Small networks on small batches: the study runs under ASan.
void small_networks(app::TrainingSpec& t) {
  t.trainer.batch_size = 32;
  t.trainer.ddpg.actor_hidden = {16, 16};
  t.trainer.ddpg.critic_hidden = {16, 16};
}

app::StudyOptions tiny(const fs::path& out) {
  app::StudyOptions o = app::StudyOptions::quick();
  o.out = out.string();
  o.max_period = 2;
  o.orbit_slopes = 6;
  o.orbit_record = 8;
  o.orbit_transient_max = 200;
  o.walk_steps = 12;
  o.basin_cells = 5;
  o.basin_steps = 15;
  o.compare_slopes = 1;
  o.compare_basin_cells = 0;
  o.compare_walk_steps = 12;
  o.compare_effort_starts = 1;
  o.sweep_slopes = 2;
  o.sweep_cells = 4;
  o.sweep_steps = 15;
  o.learning.presets = {"ddpg", "apex-2"};
  o.learning.training.budget = "600-updates";
  o.learning.training.trainer.warmup = 200;
  o.learning.training.trainer.eval_every = 300;
  o.learning.training.eval.slopes = 3;
  o.learning.training.eval.per_slope = 2;
  small_networks(o.learning.training);
  o.learning_rough.seeds = 0;  // the rough task's stage left out (WritesTheReport runs it)
  o.terrain_sd = {0.06, 0.08};
  o.terrain_walks = 6;
  o.terrain_max_steps = 200;
  o.terrain_chain_cells = 4;
  // Small maps (a design map costs a hundred times more under ASan): the PD curve through r = 0.39
  // turns back at r = 0.399 and meets the torus curve at r = 0.383.
  o.design_r_min = 0.38, o.design_r_max = 0.40;
  o.design_r_starts = {0.39};
  o.design_m2_min = 9.5, o.design_m2_max = 10.5;
  o.design_chart_points = 3;
  o.figures = have_gnuplot();
  return o;
}

std::string from_section_1(const std::string& md) {
  const auto at = md.find("## 1.");
  return at == std::string::npos ? std::string() : app::strip_wall_times(md.substr(at));
}

TEST(StudyJob, WritesTheReportAndReusesItsStages) {
  const test::TempDir tmp("study");
  const fs::path out = tmp.path() / "study";
  app::StudyOptions o = tiny(out);
  o.learning.seeds = 2;  // the smallest study with intervals (the quick study's one seed has none)
  o.learning.intervals = true;
  o.learning.bootstrap = 1000;
  // The rough task's stage, as small as its report allows: one seed of each of two presets.
  o.learning_rough.presets = {"ddpg", "apex-2"};
  o.learning_rough.seeds = 1;
  o.learning_rough.intervals = false;
  o.learning_rough.training.budget = "300-updates";
  o.learning_rough.training.trainer.warmup = 100;
  o.learning_rough.training.trainer.eval_every = 300;
  small_networks(o.learning_rough.training);
  o.learning_rough.training.eval.slopes = 2;
  o.learning_rough.training.eval.per_slope = 1;
  o.learning_rough.mfpt_walks = 5;
  o.learning_rough.mfpt_steps = 50;
  const app::StudyResult r = app::run_study(o, {});
  ASSERT_TRUE(r.complete()) << r.interruption();
  r.write();
  const std::string md = read(out / "report.md");
  for (const char* h : {"## 1. The passive gait over slope", "### Orbit diagram", "## 2. Seed Table 3 states a and b",
                        "## 3. Basins of attraction", "### Basin size over slope", "## 4. Closed-loop stability over slope",
                        "## 5. The Table 2 learning study", "### The hard task", "### The rough task",
                        "## 6. Rough terrain", "## 7. The paper's claims",
                        "## 8. Design", "### The arc-foot walker over its foot radius",
                        "### The compass gait over its mass ratio"})
    EXPECT_NE(md.find(h), std::string::npos) << h;
  EXPECT_NE(md.find("Feigenbaum"), std::string::npos);
  for (const char* f : {"continuation/branches.csv", "continuation/branches.meta.json", "orbit/orbit_summary.csv",
                        "walks/steps_a_passive.csv", "walks/steps_b_energy-best.csv", "basins/basin_a_policy.csv",
                        "compare/compare.csv", "compare/stage.json", "basin_sweep/sweep_energy-best.csv",
                        "basin_sweep/sweep_policy.meta.json", "learning/summary.csv", "learning/curves.csv",
                        "learning/runs/apex-2-seed1.policy.json", "learning/stage.json", "learning/profiles.csv",
                        "learning/curve_statistics.meta.json", "learning_rough/summary.csv",
                        "learning_rough/runs/apex-2-seed1.policy.json", "learning_rough/stage.json", "terrain/mfpt_a.csv",
                        "terrain/mfpt_b.meta.json", "terrain/mfpt_b_qsd.csv", "terrain/stage.json",
                        "design/arc_foot_curves.csv", "design/arc_foot_codim2.meta.json", "design/compass_gait_chart.csv",
                        "design/stage.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "learning/stage.started.json"));
  ASSERT_EQ(r.stages.size(), 10u);
  {  // Section 8 reads its maps: the widest interval is the chart's largest width, and the arc-foot
     // map's codim-2 points (the PD curve's turn, its 1:2 resonance) are listed.
    const auto chart = app::detail::CsvTable::read(out / "design/arc_foot_chart.csv");
    ASSERT_EQ(chart.size(), 3u);
    std::size_t widest = 0;
    for (std::size_t i = 1; i < chart.size(); ++i)
      if (*chart.number(i, "width") > *chart.number(widest, "width")) widest = i;
    const std::string line = "The widest stable interval over the 3 values of the chart: " +
                             format_g(*chart.number(widest, "width"), 4) + " rad at r = " +
                             format_g(*chart.number(widest, "parameter"), 4) + ", ";
    EXPECT_NE(md.find(line), std::string::npos) << line << "\n" << md.substr(md.find("## 8."));
    EXPECT_NE(md.find("| parameter_turning_point | 1 | 0.18"), std::string::npos) << md.substr(md.find("## 8."));
    EXPECT_NE(md.find("| resonance_1_2 | 1 | 0.20"), std::string::npos) << md.substr(md.find("## 8."));
    EXPECT_NE(md.find("with the leg mass m1 = 5 (the mass ratio m2/m1 from 1.9 to 2.1)"), std::string::npos);
    // The PD boundaries' criticality, from the curves' normal-form coefficients (both maps' are
    // supercritical there: c about 0.14 at r = 0.38 and 160 at m2 = 10).
    const std::string design = md.substr(md.find("## 8."));
    const auto first = design.find("normal-form coefficient c, at the nearest curve point, runs from ");
    ASSERT_NE(first, std::string::npos) << design;
    EXPECT_NE(design.find("normal-form coefficient c, at the nearest curve point", first + 1), std::string::npos) << design;
    EXPECT_EQ(design.find("subcritical at"), std::string::npos) << design;
  }
  // Section 5 has a row per preset with the paper's hours, section 6 a verdict per claim.
  EXPECT_NE(md.find("| ddpg | 0 / 1 / 0 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| apex-2 | 1 / 1 / 0 | "), std::string::npos) << md;
  EXPECT_NE(md.find(" | 6.4 h |"), std::string::npos);
  EXPECT_NE(md.find("| Ape-X DPG learns faster than DDPG+PER (apex-2;"), std::string::npos);
  EXPECT_NE(md.find("| Ape-X DPG learns better than DDPG+PER (apex-2)"), std::string::npos);
  // The rough task: its own rows, the final MFPT among them, and its claims.
  EXPECT_NE(md.find("final policy's MFPT [steps]: IQM |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Ape-X DPG learns faster than DDPG+PER on rough ground (apex-2;"), std::string::npos);
  EXPECT_NE(md.find("| Ape-X DPG's final policy walks longer on rough ground (apex-2;"), std::string::npos) << md;
  // The statistics over seeds: aggregates with intervals, and 2 seeds a preset can never be
  // separated (the permutation test's smallest p is 1/3).
  EXPECT_NE(md.find("updates to it: IQM [95%]"), std::string::npos) << md;
  EXPECT_NE(md.find("P(an apex-2 run needs fewer updates)"), std::string::npos) << md;
  for (const char* claim : {"| Ape-X DPG learns faster than DDPG+PER (apex-2;", "| Ape-X DPG learns better than DDPG+PER (apex-2)"}) {
    const auto at = md.find(claim);
    ASSERT_NE(at, std::string::npos) << claim;
    const std::string row = md.substr(at, md.find('\n', at) - at);
    EXPECT_NE(row.find("| not separable ("), std::string::npos) << row;
  }
  EXPECT_NE(md.find("| The learned policy has a larger basin of attraction than energy shaping"), std::string::npos);
  // Sections 3 and 4 use two different slices: each is named where it is defined, and the claims
  // say which one they use.
  EXPECT_EQ(md.find("standard slice"), std::string::npos);
  EXPECT_NE(md.find("The default box slice: theta1 x dtheta1 over the `basin` command's default box"), std::string::npos);
  EXPECT_NE(md.find("The gait neighbourhood slice (not the default box slice of section 3): theta1 x dtheta1 within "
                    "+-40% of the passive period-1 gait"), std::string::npos);
  EXPECT_NE(md.find("converged share of the default box slice (section 3) through state a:"), std::string::npos);
  EXPECT_NE(md.find("stable slope range (section 4; a non-empty basin in the gait neighbourhood slice)"), std::string::npos);
  for (const auto& s : r.stages) EXPECT_FALSE(s.reused) << s.name;
  if (o.figures) {
    for (const char* f : {"continuation/branches.png", "orbit/orbit.png", "walks/trajectory_a_policy.png",
                          "basins/basin_b_passive.png", "compare/compare.png", "basin_sweep/sweep_passive.png",
                          "learning/curve_statistics.png", "learning/statistics.png", "learning/profiles.png",
                          "learning_rough/profiles.png", "terrain/mfpt_a.png", "terrain/mfpt_b.png", "design/arc_foot_curves.png",
                          "design/compass_gait_chart.png"}) {
      EXPECT_TRUE(fs::exists(out / f)) << f;
      EXPECT_NE(md.find(std::string("](") + f + ")"), std::string::npos) << f;
    }
    EXPECT_NE(read(out / "report.html").find("data:image/png;base64,"), std::string::npos);
  }
  {  // every table of report.md is a table of report.html (GitHub-flavoured Markdown)
    const std::string html = read(out / "report.html");
    std::size_t md_tables = 0, html_tables = 0;
    for (std::size_t at = md.find("\n|---"); at != std::string::npos; at = md.find("\n|---", at + 1)) ++md_tables;
    for (std::size_t at = html.find("<table>"); at != std::string::npos; at = html.find("<table>", at + 1)) ++html_tables;
    EXPECT_GT(md_tables, 5u);
    EXPECT_EQ(html_tables, md_tables);
    EXPECT_EQ(html.find("|---"), std::string::npos);
  }
  const auto stamp = fs::last_write_time(out / "orbit/orbit.csv");

  const app::StudyResult again = app::run_study(o, {});
  ASSERT_TRUE(again.complete());
  again.write();
  for (const auto& s : again.stages) EXPECT_TRUE(s.reused) << s.name;
  EXPECT_EQ(fs::last_write_time(out / "orbit/orbit.csv"), stamp);
  const std::string md2 = read(out / "report.md");
  EXPECT_NE(md2.find("| orbit | reused |"), std::string::npos);
  // Apart from the stage table, a reused study reports what the fresh one did.
  EXPECT_EQ(md2.substr(md2.find("## 1.")), md.substr(md.find("## 1.")));

  // One digit edited in a finished stage's CSV: that stage runs again (from an empty folder), the
  // note and the report say why, and the edited value reaches nothing. (The orbit stage here and
  // below: the cheapest to run again, which matters under ASan.)
  const fs::path csv = out / "orbit/orbit.csv";
  const std::string original = read(csv);
  std::string edited = original;
  const auto digit = edited.find_first_of("0123456789", edited.find('\n'));
  ASSERT_NE(digit, std::string::npos);
  edited[digit] = edited[digit] == '9' ? '8' : static_cast<char>(edited[digit] + 1);
  std::ofstream(csv, std::ios::binary) << edited;
  std::vector<std::string> edit_notes;
  app::RunContext edit_ctx;
  edit_ctx.log = [&](const std::string& l) { edit_notes.push_back(l); };
  const app::StudyResult after_edit = app::run_study(o, edit_ctx);
  ASSERT_TRUE(after_edit.complete());
  after_edit.write();
  for (const auto& s : after_edit.stages) {
    EXPECT_EQ(s.reused, s.name != "orbit") << s.name;
    EXPECT_EQ(s.rerun_reason.empty(), s.name != "orbit") << s.name << ": " << s.rerun_reason;
  }
  EXPECT_NE(std::find(edit_notes.begin(), edit_notes.end(),
                      "study: orbit: orbit/orbit.csv was changed after the stage wrote it; the stage runs again"),
            edit_notes.end());
  EXPECT_EQ(read(csv), original);
  const std::string md3 = read(out / "report.md");
  EXPECT_NE(md3.find("| orbit | computed, "), std::string::npos) << md3;
  EXPECT_NE(md3.find(" (again: orbit/orbit.csv was changed after the stage wrote it) |"), std::string::npos);
  EXPECT_EQ(md3.substr(md3.find("## 1.")), md.substr(md.find("## 1.")));
  // A removed file (a figure, a meta.json) is found the same way.
  fs::remove(out / "orbit/orbit.meta.json");
  const app::StudyResult after_removal = app::run_study(o, {});
  for (const auto& s : after_removal.stages)
    EXPECT_EQ(s.rerun_reason, s.name == "orbit" ? "orbit/orbit.meta.json is missing" : "") << s.name;
  EXPECT_TRUE(fs::exists(out / "orbit/orbit.meta.json"));

  // Changed options run the stage they touch again, and only it.
  app::StudyOptions more = o;
  more.orbit_record = 9;
  const app::StudyResult third = app::run_study(more, {});
  for (const auto& s : third.stages) EXPECT_EQ(s.reused, s.name != "orbit") << s.name;

  // A changed learning study starts from an empty folder (the learning-study job refuses runs
  // made with other flags): the old runs are gone, the new ones are there.
  more.learning.presets = {"ddpg"};
  std::vector<std::string> notes;
  app::RunContext ctx;
  ctx.log = [&](const std::string& l) { notes.push_back(l); };
  const app::StudyResult fourth = app::run_study(more, ctx);
  ASSERT_TRUE(fourth.complete()) << fourth.interruption();
  for (const auto& s : fourth.stages) EXPECT_EQ(s.reused, s.name != "learning") << s.name;
  EXPECT_FALSE(fs::exists(out / "learning/runs/apex-2-seed1.json"));
  EXPECT_TRUE(fs::exists(out / "learning/runs/ddpg-seed1.json"));
  EXPECT_NE(std::find(notes.begin(), notes.end(), "study: learning: options changed, its earlier files are removed"), notes.end());
}

TEST(StudyJob, AStoppedStudyGoesOnFromItsFinishedStagesAndReportsWhatAFreshOneDoes) {
  const test::TempDir tmp("study_stop");
  const fs::path out = tmp.path() / "stopped";
  const app::StudyOptions o = tiny(out);
  std::atomic<bool> stop{false};
  std::vector<std::string> notes;
  std::string stop_after;  // stop when a note starts with this and is not the start of a training run
  app::RunContext ctx;
  ctx.stop = &stop;
  ctx.log = [&](const std::string& l) {
    notes.push_back(l);
    if (!stop_after.empty() && l.rfind(stop_after, 0) == 0 && l.find(": training (") == std::string::npos) stop = true;
  };
  auto reused = [](const app::StudyResult& r) {
    std::vector<std::string> v;
    for (const auto& s : r.stages)
      if (s.reused) v.push_back(s.name);
    return v;
  };

  // Stopped between two stages: the finished ones have their stage.json, no report is written.
  stop_after = "study: walks: done";
  const app::StudyResult first = app::run_study(o, ctx);
  EXPECT_FALSE(first.complete());
  EXPECT_NE(first.interruption().find("finished stages are kept"), std::string::npos) << first.interruption();
  first.write();
  EXPECT_FALSE(fs::exists(out / "report.md"));
  for (const char* s : {"continuation", "orbit", "walks"}) EXPECT_TRUE(fs::exists(out / s / "stage.json")) << s;
  EXPECT_FALSE(fs::exists(out / "basins"));

  // Stopped inside the learning study, after its first run: that run is kept.
  stop = false;
  stop_after = "ddpg-seed1: ";
  const app::StudyResult second = app::run_study(o, ctx);
  EXPECT_FALSE(second.complete());
  EXPECT_NE(second.interruption().find("learning study (1 of 2 runs finished"), std::string::npos) << second.interruption();
  EXPECT_EQ(reused(second), (std::vector<std::string>{"continuation", "orbit", "walks"}));
  EXPECT_TRUE(fs::exists(out / "learning/runs/ddpg-seed1.json"));
  EXPECT_FALSE(fs::exists(out / "learning/runs/apex-2-seed1.json"));
  EXPECT_FALSE(fs::exists(out / "learning/stage.json"));

  // The rerun reuses every finished stage and the finished learning run, and is stopped inside the
  // rough-terrain stage, after some of its Monte Carlo walks: their units stay in the job's checkpoint.
  stop = false;
  stop_after.clear();
  notes.clear();
  StopAfterWalks sink(stop, 8);
  ctx.progress = &sink;
  const app::StudyResult third = app::run_study(o, ctx);
  EXPECT_FALSE(third.complete());
  EXPECT_EQ(reused(third), (std::vector<std::string>{"continuation", "orbit", "walks", "basins", "basin_sweep", "compare"}));
  EXPECT_NE(std::find(notes.begin(), notes.end(), "ddpg-seed1: done before, kept"), notes.end());
  EXPECT_FALSE(fs::exists(out / "learning/runs/apex-2-seed1.ckpt"));  // a finished run leaves no checkpoint
  EXPECT_TRUE(fs::exists(out / "terrain/mfpt_a.csv.partial.json"));
  EXPECT_FALSE(fs::exists(out / "terrain/stage.json"));

  // The next run goes on from the checkpoint.
  stop = false;
  ctx.progress = nullptr;
  const app::StudyResult fourth = app::run_study(o, ctx);
  ASSERT_TRUE(fourth.complete()) << fourth.interruption();
  fourth.write();
  EXPECT_EQ(reused(fourth), (std::vector<std::string>{"continuation", "orbit", "walks", "basins", "basin_sweep", "compare",
                                                      "learning"}));
  EXPECT_FALSE(fs::exists(out / "terrain/mfpt_a.csv.partial.json"));

  // A study never stopped, on one thread, reports the same numbers (wall times apart).
  const fs::path fresh_out = tmp.path() / "fresh";
  app::RunContext one;
  one.threads = 1;
  const app::StudyResult fresh = app::run_study(tiny(fresh_out), one);
  ASSERT_TRUE(fresh.complete());
  fresh.write();
  const std::string a = from_section_1(read(out / "report.md")), b = from_section_1(read(fresh_out / "report.md"));
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

// A stop requested at each boundary between two jobs or two stages in turn (RunContext's test
// hook, no timer): each stopped run is incomplete, says how to go on and leaves the earlier
// report as it was; the run after the last boundary writes the report a fresh study writes.
TEST(StudyJob, AStopAtEachBoundaryLeavesTheEarlierReportAndTheLastRunReportsWhatAFreshOneDoes) {
  const test::TempDir tmp("study_boundaries");
  const fs::path out = tmp.path() / "stopped";
  const app::StudyOptions o = tiny(out);
  fs::create_directories(out);
  std::ofstream(out / "report.md") << "the earlier report\n";
  std::ofstream(out / "report.html") << "<p>the earlier report</p>\n";
  std::atomic<bool> stop{false};
  std::vector<std::string> stopped_at;  // every moment a run was stopped at, in order
  app::RunContext ctx;
  ctx.stop = &stop;
  ctx.command_line = "saunter study --out stopped";
  ctx.at_boundary = [&](const std::string& moment) {
    if (stop || std::find(stopped_at.begin(), stopped_at.end(), moment) != stopped_at.end()) return;
    stopped_at.push_back(moment);
    stop = true;
  };
  int runs = 0;
  for (;; ++runs) {
    ASSERT_LT(runs, 60) << "the study never finished";
    stop = false;
    const app::StudyResult r = app::run_study(o, ctx);
    if (r.complete()) {
      r.write();
      break;
    }
    const std::string& moment = stopped_at.back();
    EXPECT_NE(r.interruption().find("to go on, run:\n  saunter study --out stopped"), std::string::npos)
        << moment << ": " << r.interruption();
    EXPECT_EQ(r.interruption().find("run the same study again"), std::string::npos) << r.interruption();
    r.write();
    EXPECT_EQ(read(out / "report.md"), "the earlier report\n") << moment;
    EXPECT_EQ(read(out / "report.html"), "<p>the earlier report</p>\n") << moment;
  }
  // Every stage's start, every job of every stage, and the moment before the report.
  EXPECT_EQ(stopped_at.size(), static_cast<std::size_t>(runs));
  for (const char* m : {"before stage continuation", "after job continuation/continuation", "before stage walks",
                        "after job walks/walk a_passive", "after the job of basins/basin_a_passive_attractors.csv",
                        "after the job of basins/basin_b_policy_attractors.csv", "after job learning/learning study",
                        "after the job of terrain/mfpt_a_qsd.csv", "before stage terrain", "before the report"})
    EXPECT_NE(std::find(stopped_at.begin(), stopped_at.end(), m), stopped_at.end()) << m;
  EXPECT_GE(runs, 30);

  const fs::path fresh_out = tmp.path() / "fresh";
  const app::StudyResult fresh = app::run_study(tiny(fresh_out), {});
  ASSERT_TRUE(fresh.complete());
  fresh.write();
  const std::string a = from_section_1(read(out / "report.md")), b = from_section_1(read(fresh_out / "report.md"));
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

// --terrain reaches the stages that walk and no other: a flat study, then the same study on rough
// ground, which computes again only the walks, basins, comparison and learning study (their
// identity holds the terrain) and reuses the rest; each of those four records the terrain in its
// files, the others do not, and the report says which ground each part of it is on.
TEST(StudyJob, RoughGroundReachesTheStagesThatWalkAndNoOther) {
  const test::TempDir tmp("study_rough");
  const fs::path out = tmp.path() / "study";
  app::StudyOptions o = tiny(out);
  o.learning.seeds = 1;
  o.learning.intervals = false;
  o.learning.presets = {"ddpg"};
  o.figures = false;
  const app::StudyResult flat = app::run_study(o, {});
  ASSERT_TRUE(flat.complete());
  flat.write();
  EXPECT_EQ(read(out / "report.md").find("Ground: rough"), std::string::npos);
  EXPECT_EQ(read(out / "walks/steps_a_passive.meta.json").find("\"terrain\""), std::string::npos);

  o.terrain.terrain = "normal:sd=0.004";
  o.terrain.terrain_seed = 7;
  const app::StudyResult rough = app::run_study(o, {});
  ASSERT_TRUE(rough.complete());
  rough.write();
  const std::set<std::string> walking{"walks", "basins", "compare", "learning"};
  for (const auto& s : rough.stages) EXPECT_EQ(s.reused, walking.count(s.name) == 0) << s.name;
  auto terrain_of = [&](const fs::path& meta) {
    const auto j = nlohmann::json::parse(read(out / meta));
    return j.contains("terrain") ? j["terrain"] : nlohmann::json();
  };
  for (const char* meta : {"walks/steps_a_passive.meta.json", "walks/steps_b_energy-best.meta.json",
                           "basins/basin_a_passive.meta.json", "compare/compare.meta.json"}) {
    const auto t = terrain_of(meta);
    ASSERT_FALSE(t.is_null()) << meta;
    EXPECT_EQ(t.value("seed", 0), 7) << meta << " " << t.dump();
  }
  EXPECT_NE(read(out / "learning/runs/ddpg-seed1.json").find("normal"), std::string::npos);
  for (const char* meta : {"continuation/branches.meta.json", "orbit/orbit.meta.json", "design/arc_foot_curves.meta.json"})
    EXPECT_TRUE(terrain_of(meta).is_null()) << meta;
  // A basin on rough ground labels its cells by survival (walking or fell), with no attractors.
  const auto basin = app::detail::CsvTable::read(out / "basins/basin_a_passive.csv");
  ASSERT_GT(basin.size(), 0u);
  for (std::size_t i = 0; i < basin.size(); ++i)
    EXPECT_TRUE(basin.at(i, "label") == "walking" || basin.at(i, "label") == "fell") << basin.at(i, "label");
  const std::string md = read(out / "report.md");
  EXPECT_NE(md.find("Ground: rough, `normal:sd=0.004` (terrain seed 7, preview step;"), std::string::npos)
      << md.substr(0, 2000);
}

TEST(StudyJob, StripsWallTimesOnly) {
  EXPECT_EQ(app::strip_wall_times("| orbit | computed, 12.5 s wall |\n| 1.2e-05 s wall | 3 s walls 4 s\n"),
            "| orbit | computed, - s wall |\n| - s wall | 3 s walls 4 s\n");
}

TEST(StudyJob, RefusesALearningBudgetOfWallTimeBeforeAnyStage) {
  const test::TempDir tmp("study_budget");
  app::StudyOptions o = tiny(tmp.path() / "study");
  o.learning.training.budget = "2m";
  try {
    (void)app::run_study(o, {});
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "learning.training.budget");
  }
  o.learning.training.budget = "600-updates";
  o.learning.presets = {"ddpg", "apex-3"};
  try {
    (void)app::run_study(o, {});
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "learning.presets");
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "study"));
}

TEST(StudyJob, RefusesAnOutputThatIsAFile) {
  const test::TempDir tmp("study_file");
  const fs::path f = tmp.path() / "a_file";
  std::ofstream(f) << "x";
  app::StudyOptions o;
  o.out = f.string();
  try {
    (void)app::run_study(o, {});
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "out");
  }
  EXPECT_EQ(read(f), "x");
}

}  // namespace
}  // namespace saunter
