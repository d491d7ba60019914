// Golden outputs: every subcommand on small inputs, compared file by file with the outputs recorded
// in tests/golden/ (tests/golden/README.md says how they were made and what is normalised).
// SAUNTER_GOLDEN_RECORD=1 rewrites the recorded files instead of comparing (a deliberate change).
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

struct GoldenCase {
  std::string name, args;
  friend void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.args; }
};

std::vector<GoldenCase> golden_cases() {
  std::ifstream in(source_dir() / "tests/golden/cases.txt");
  std::vector<GoldenCase> cases;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    cases.push_back({line.substr(0, tab), line.substr(tab + 1)});
  }
  return cases;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from.empty()) return s;
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
  return s;
}

// Wall-clock figures differ from run to run; paths differ from machine to machine.
const std::set<std::string> kTimingKeys{"wall_time", "elapsed_seconds", "seconds", "time_to_threshold"};

void normalise_json(nlohmann::json& j, const std::string& dir) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (kTimingKeys.count(it.key()) && it.value().is_number()) it.value() = 0;
      else if (it.key() == "curve" && it.value().is_array()) {
        for (auto& row : it.value())
          if (row.is_array() && !row.empty()) row[0] = 0;  // learning-study run records: wall time first
      } else normalise_json(it.value(), dir);
    }
  } else if (j.is_array()) {
    for (auto& e : j) normalise_json(e, dir);
  } else if (j.is_string()) {
    std::string s = replace_all(j.get<std::string>(), "'" SAUNTER_EXE "'", "saunter");
    s = replace_all(s, SAUNTER_EXE, "saunter");
    s = replace_all(s, dir + "/", "");
    s = replace_all(s, source_dir().string(), "$SRC");
    j = s;
  }
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

std::string normalise_csv(const std::string& text) {
  std::stringstream in(text);
  std::string line, out;
  std::vector<bool> drop;
  bool header = true;
  while (std::getline(in, line)) {
    const auto f = split(line);
    if (header) {
      for (const auto& h : f) drop.push_back(kTimingKeys.count(h) > 0);
      header = false;
    }
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (i) out += ',';
      out += i < drop.size() && drop[i] ? "0" : f[i];
    }
    out += '\n';
  }
  return out;
}

std::string normalised(const fs::path& p, const std::string& dir) {
  const std::string raw = slurp(p);
  const std::string name = p.filename().string();
  if (p.extension() == ".json" || name == "stdout.txt") {
    auto j = nlohmann::json::parse(raw, nullptr, false);
    if (j.is_discarded()) return raw;
    normalise_json(j, dir);
    return j.dump(1) + "\n";
  }
  if (p.extension() == ".csv") return normalise_csv(raw);
  return raw;
}

class GoldenCli : public Cli, public ::testing::WithParamInterface<GoldenCase> {
 protected:
  void SetUp() override { Cli::SetUp(); }
};

TEST_P(GoldenCli, OutputsEqualTheRecordedOnes) {
  const GoldenCase& c = GetParam();
  const std::string args = replace_all(c.args, "$SRC", source_dir().string());
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << args << "\n" << r.err;
  const bool json = args.find("--json") != std::string::npos;
  if (json) std::ofstream(dir_ / "stdout.txt") << r.out;
  const fs::path golden = source_dir() / "tests/golden" / c.name;
  std::vector<fs::path> produced;
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    if (e.is_regular_file() && e.path().extension() != ".ckpt") produced.push_back(fs::relative(e.path(), dir_));
  std::sort(produced.begin(), produced.end());
  const std::string dir = fs::weakly_canonical(dir_).string();

  if (std::getenv("SAUNTER_GOLDEN_RECORD")) {
    fs::remove_all(golden);
    for (const auto& rel : produced) {
      fs::create_directories((golden / rel).parent_path());
      std::ofstream(golden / rel, std::ios::binary) << normalised(dir_ / rel, dir);
    }
    GTEST_SKIP() << "recorded " << produced.size() << " files in " << golden;
  }
  ASSERT_TRUE(fs::is_directory(golden)) << "no recorded outputs for " << c.name;
  std::vector<fs::path> expected;
  for (const auto& e : fs::recursive_directory_iterator(golden))
    if (e.is_regular_file()) expected.push_back(fs::relative(e.path(), golden));
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(produced, expected) << "the run wrote other files than the recorded run";
  for (const auto& rel : expected) {
    if (!fs::exists(dir_ / rel)) continue;
    EXPECT_EQ(normalised(dir_ / rel, dir), slurp(golden / rel)) << c.name << ": " << rel.string() << " differs";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, GoldenCli, ::testing::ValuesIn(golden_cases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& i) { return i.param.name; });

}  // namespace
}  // namespace saunter::test
