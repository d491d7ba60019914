// Golden outputs: every subcommand on small inputs, compared file by file with the outputs recorded
// in tests/golden/ (tests/golden/README.md says how they were made and what is normalised).
// SAUNTER_GOLDEN_RECORD=1 rewrites the recorded files instead of comparing (a deliberate change).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <tuple>

#include <gtest/gtest.h>

#include "cli/cli_fixture.hpp"
#include "golden/golden_files.hpp"
#include "saunter/sim/simd_target.hpp"
#include "scoped_env.hpp"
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

// The runs whose numbers come from the ensemble's kernels (the arc-foot walker on SIMD lanes): a
// basin, an orbit diagram, evaluations (passive and a policy's torques), training (the units'
// episodes). The comparison and the learning study run the same paths again, at 3x the cost.
const std::vector<std::string> kEnsembleCases = {"basin_direct", "bifurcation_continue", "evaluate_policy", "evaluate_passive",
                                                  "train_ddpg", "train_apex"};

// Every maximal run of number characters of `s` split out: the rest must match exactly, the numbers
// to `rel` (relative, or absolute below 1). Returns the first mismatch, or "".
std::string numeric_mismatch(const std::string& a, const std::string& b, double rel) {
  const auto numeric = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == 'e'; };
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (numeric(a[i]) && numeric(b[j])) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && numeric(a[ie])) ++ie;
      while (je < b.size() && numeric(b[je])) ++je;
      const std::string x = a.substr(i, ie - i), y = b.substr(j, je - j);
      char* end_x = nullptr;
      char* end_y = nullptr;
      const double u = std::strtod(x.c_str(), &end_x), v = std::strtod(y.c_str(), &end_y);
      const bool parsed = *end_x == '\0' && *end_y == '\0' && !x.empty() && !y.empty();
      if (parsed ? std::abs(u - v) > rel * std::max(1.0, std::abs(v)) : x != y) return x + " against " + y;
      i = ie;
      j = je;
    } else if (a[i++] != b[j++]) {
      return "text at offset " + std::to_string(i - 1);
    }
  }
  return i == a.size() && j == b.size() ? "" : "length";
}

class GoldenCliTargets : public Cli, public ::testing::WithParamInterface<std::tuple<std::string, SimdTarget>> {};

// The ensemble's runs under each SIMD target the processor runs (GoldenCli runs the widest): the
// recorded files exactly on the targets with FMA (the goldens were recorded on avx512), and without
// FMA (sse2, or no SIMD at all: the scalar step map) every number within 1e-9.
TEST_P(GoldenCliTargets, EnsembleRunsGiveTheRecordedOutputs) {
  const auto& [name, target] = GetParam();
  const std::vector<SimdTarget> here = available_simd_targets();
  if (std::find(here.begin(), here.end(), target) == here.end()) GTEST_SKIP() << "this processor cannot run " << to_string(target);
  const ScopedEnv simd("SAUNTER_SIMD", std::string(to_string(target)));
  const std::string args = with_source_dir(golden_case(name).args);
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << args << "\n" << r.err;
  if (args.find("--json") != std::string::npos) std::ofstream(dir_ / "stdout.txt") << r.out;
  const fs::path golden = golden_dir(name);
  const std::vector<fs::path> expected = output_files(golden);
  EXPECT_EQ(output_files(dir_), expected);
  const bool exact = target == SimdTarget::avx2 || target == SimdTarget::avx512;
  for (const auto& rel : expected) {
    if (!fs::exists(dir_ / rel)) continue;
    const std::string got = normalised_output(dir_ / rel, dir_), want = slurp(golden / rel);
    if (exact) {
      EXPECT_EQ(got, want) << name << " on " << to_string(target) << ": " << rel.string() << " differs";
    } else {
      EXPECT_EQ(numeric_mismatch(got, want, 1e-9), "") << name << " on " << to_string(target) << ": " << rel.string();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryTarget, GoldenCliTargets,
                         ::testing::Combine(::testing::ValuesIn(kEnsembleCases),
                                            ::testing::Values(SimdTarget::avx2, SimdTarget::sse2, SimdTarget::scalar)),
                         [](const ::testing::TestParamInfo<std::tuple<std::string, SimdTarget>>& i) {
                           return std::get<0>(i.param) + "_" + std::string(to_string(std::get<1>(i.param)));
                         });

}  // namespace
}  // namespace saunter::test
