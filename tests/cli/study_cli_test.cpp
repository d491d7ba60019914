// saunter study on the command line: bad input is one line, exit 2, nothing written.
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

}  // namespace
}  // namespace saunter::test
