// The study job on a study smaller than --quick: the report has its sections (and figures when
// gnuplot is installed), every stage has its files, and a second run reuses every stage.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "saunter/app/study_job.hpp"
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
  o.figures = have_gnuplot();
  return o;
}

TEST(StudyJob, WritesTheReportAndReusesItsStages) {
  const test::TempDir tmp("study");
  const fs::path out = tmp.path() / "study";
  const app::StudyOptions o = tiny(out);
  const app::StudyResult r = app::run_study(o, {});
  ASSERT_TRUE(r.complete()) << r.interruption();
  r.write();
  const std::string md = read(out / "report.md");
  for (const char* h : {"## 1. The passive gait over slope", "### Orbit diagram", "## 2. Seed Table 3 states a and b",
                        "## 3. Basins of attraction", "## 4. Closed-loop stability over slope"})
    EXPECT_NE(md.find(h), std::string::npos) << h;
  EXPECT_NE(md.find("Feigenbaum"), std::string::npos);
  for (const char* f : {"continuation/branches.csv", "continuation/branches.meta.json", "orbit/orbit_summary.csv",
                        "walks/steps_a_passive.csv", "walks/steps_b_energy-best.csv", "basins/basin_a_policy.csv",
                        "compare/compare.csv", "compare/stage.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  ASSERT_EQ(r.stages.size(), 5u);
  for (const auto& s : r.stages) EXPECT_FALSE(s.reused) << s.name;
  if (o.figures) {
    for (const char* f : {"continuation/branches.png", "orbit/orbit.png", "walks/trajectory_a_policy.png",
                          "basins/basin_b_passive.png", "compare/compare.png"}) {
      EXPECT_TRUE(fs::exists(out / f)) << f;
      EXPECT_NE(md.find(std::string("](") + f + ")"), std::string::npos) << f;
    }
    if (r.html_note.empty()) {
      EXPECT_NE(read(out / "report.html").find("data:image/png;base64,"), std::string::npos);
    }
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

  // Changed options run the stage they touch again, and only it.
  app::StudyOptions more = o;
  more.walk_steps = 14;
  const app::StudyResult third = app::run_study(more, {});
  for (const auto& s : third.stages) EXPECT_EQ(s.reused, s.name != "walks") << s.name;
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
