// Golden outputs: every subcommand on small inputs, compared file by file with the outputs recorded
// in tests/golden/ (tests/golden/README.md says how they were made and what is normalised).
// SAUNTER_GOLDEN_RECORD=1 rewrites the recorded files instead of comparing (a deliberate change).
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "cli/cli_fixture.hpp"
#include "golden/golden_files.hpp"
#include "test_support.hpp"

namespace saunter::test {

void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.args; }

namespace {

std::string with_source_dir(std::string s) {
  const std::string key = "$SRC";
  for (std::size_t p; (p = s.find(key)) != std::string::npos;) s.replace(p, key.size(), source_dir().string());
  return s;
}

class GoldenCli : public Cli, public ::testing::WithParamInterface<GoldenCase> {};

TEST_P(GoldenCli, OutputsEqualTheRecordedOnes) {
  const GoldenCase& c = GetParam();
  const std::string args = with_source_dir(c.args);
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << args << "\n" << r.err;
  if (args.find("--json") != std::string::npos) std::ofstream(dir_ / "stdout.txt") << r.out;
  const fs::path golden = golden_dir(c.name);
  const std::vector<fs::path> produced = output_files(dir_);

  if (std::getenv("SAUNTER_GOLDEN_RECORD")) {
    fs::remove_all(golden);
    for (const auto& rel : produced) {
      fs::create_directories((golden / rel).parent_path());
      std::ofstream(golden / rel, std::ios::binary) << normalised_output(dir_ / rel, dir_);
    }
    GTEST_SKIP() << "recorded " << produced.size() << " files in " << golden;
  }
  ASSERT_TRUE(fs::is_directory(golden)) << "no recorded outputs for " << c.name;
  const std::vector<fs::path> expected = output_files(golden);
  EXPECT_EQ(produced, expected) << "the run wrote other files than the recorded run";
  for (const auto& rel : expected) {
    if (!fs::exists(dir_ / rel)) continue;
    EXPECT_EQ(normalised_output(dir_ / rel, dir_), slurp(golden / rel)) << c.name << ": " << rel.string() << " differs";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, GoldenCli, ::testing::ValuesIn(golden_cases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& i) { return i.param.name; });

}  // namespace
}  // namespace saunter::test
