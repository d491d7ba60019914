// saunter study on the command line: bad input is one line, exit 2, nothing written; the --quick
// study (what CI runs of the main job) writes its report with every section and says where it is.
#include "cli/cli_fixture.hpp"

namespace saunter::test {
namespace {

using StudyCli = Cli;

TEST_F(StudyCli, OutNamingAFileIsBadInput) {
  std::ofstream(dir_ / "taken") << "x";
  const CliRun r = run("study --out taken --quick");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "taken"), "x");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 1);
}

TEST_F(StudyCli, QuickStudyWritesTheReportAndSaysWhereItIs) {
  const CliRun r = run("study --quick --out q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote q/report.md"), std::string::npos) << r.out;
  const std::string md = slurp(dir_ / "q/report.md");
  for (const char* h : {"## 1. ", "## 2. ", "## 3. ", "### Basin size over slope", "## 4. ", "## 5. The Table 2 learning study",
                        "## 6. Rough terrain", "## 7. The paper's claims"})
    EXPECT_NE(md.find(h), std::string::npos) << h;
  // One learning seed per preset, all four of Table 2.
  for (const char* p : {"ddpg", "apex-2", "apex-4", "apex-6"})
    EXPECT_TRUE(fs::exists(dir_ / "q/learning/runs" / (std::string(p) + "-seed1.json"))) << p;
  EXPECT_FALSE(fs::exists(dir_ / "q/learning/runs/ddpg-seed2.json"));
}

// The study sends itself a signal at a chosen boundary (SAUNTER_TEST_SIGNAL_AT, no timer): before
// its first stage (SIGINT), after the continuation's job (SIGTERM), and between two jobs of the
// walks stage (SIGINT) and of the basins stage (SIGTERM: this once wrote an empty report). Each
// run exits 130 with the resume line, prints no "wrote", and leaves the earlier report as it was.
TEST_F(StudyCli, ASignalBetweenJobsOrStagesExits130AndLeavesTheEarlierReport) {
  fs::create_directories(dir_ / "q");
  std::ofstream(dir_ / "q/report.md") << "earlier\n";
  std::ofstream(dir_ / "q/report.html") << "earlier html\n";
  for (const char* at : {"1", "2:TERM", "5", "11:TERM"}) {
    ::setenv("SAUNTER_TEST_SIGNAL_AT", at, 1);
    const CliRun r = run("study --quick --out q");
    ::unsetenv("SAUNTER_TEST_SIGNAL_AT");
    EXPECT_EQ(r.code, 130) << at << "\n" << r.err;
    EXPECT_NE(r.err.find("saunter: test hook: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("to go on, run:\n  saunter study --quick --out q\n"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
    EXPECT_EQ(slurp(dir_ / "q/report.md"), "earlier\n") << at;
    EXPECT_EQ(slurp(dir_ / "q/report.html"), "earlier html\n") << at;
  }
  EXPECT_TRUE(fs::exists(dir_ / "q/walks/stage.json"));
  EXPECT_TRUE(fs::exists(dir_ / "q/basins/basin_a_passive.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "q/basins/stage.json"));
}

}  // namespace
}  // namespace saunter::test
