// saunter design-map end to end: the curves and codim-2 CSVs with their meta.json, the JSON
// document, and bad input refused before any work (exit 2, one line, nothing written).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

using DesignMapCli = Cli;

// The PD curve of the seed walker over the foot radius at leg length 1, in a narrow window.
const std::string kRun = "design-map --model arc-foot --parameter r,l2:-1,l1:-1 --param-min 0.25 --param-max 0.35 "
                         "--slope-min 0.12 --slope-max 0.16 --slope 0.13 --guess 0.4872,-1.7274,3.6888";

TEST_F(DesignMapCli, WritesCurvesCodim2AndMetadata) {
  const CliRun r = run(kRun + " --out curves.csv --codim2 codim2.csv --chart chart.csv --chart-points 5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws if anything else is printed
  EXPECT_EQ(j["parameter"], "r");
  EXPECT_EQ(j["direction"], "r,l2:-1,l1:-1");
  ASSERT_EQ(j["curves"].size(), 1u) << r.out;
  EXPECT_EQ(j["curves"][0]["type"], "period_doubling");
  const auto curves = read_csv(dir_ / "curves.csv");
  const std::vector<std::string> head{"curve", "type", "period", "slope", "parameter", "theta1", "dtheta1", "dtheta2",
                                      "critical", "spectral_radius", "pd_coefficient", "mult_re_1", "mult_im_1", "mult_re_2",
                                      "mult_im_2", "mult_re_3", "mult_im_3"};
  EXPECT_EQ(curves.header, head);
  ASSERT_GT(curves.rows.size(), 5u);
  double lo = 1, hi = 0;
  for (std::size_t i = 0; i < curves.rows.size(); ++i) {
    EXPECT_LT(curves.num(i, "critical"), 1e-8);
    EXPECT_GT(curves.num(i, "pd_coefficient"), 0);  // supercritical on this stretch (docs/design.md)
    lo = std::min(lo, curves.num(i, "parameter")), hi = std::max(hi, curves.num(i, "parameter"));
  }
  EXPECT_LT(lo, 0.26);
  EXPECT_GT(hi, 0.34);
  const auto codim2 = read_csv(dir_ / "codim2.csv");
  EXPECT_EQ(codim2.header.front(), "type");
  const auto meta = nlohmann::json::parse(slurp(dir_ / "curves.meta.json"));
  EXPECT_EQ(meta["kind"], "design_map_curves");
  EXPECT_EQ(meta["direction"], "r,l2:-1,l1:-1");
  EXPECT_TRUE(fs::exists(dir_ / "codim2.meta.json"));
  // The chart at r = 0.25, 0.275, ..., 0.35: stable from the lowest slope up to the PD curve, which
  // rises with the radius (continue's PD at r = 0.3 is at slope 0.1398786).
  const auto chart = read_csv(dir_ / "chart.csv");
  const std::vector<std::string> ch{"parameter", "stable_min", "stable_max", "width", "bound", "curve"};
  EXPECT_EQ(chart.header, ch);
  ASSERT_EQ(chart.rows.size(), 5u);
  EXPECT_EQ(chart.num(2, "parameter"), 0.3);
  EXPECT_NEAR(chart.num(2, "stable_max"), 0.1398786, 1e-4);
  EXPECT_EQ(chart.text(2, "bound"), "period_doubling");
  for (std::size_t i = 1; i < 5; ++i) EXPECT_GT(chart.num(i, "stable_max"), chart.num(i - 1, "stable_max"));
}

TEST_F(DesignMapCli, BadInputGetsOneLineAndExitCode2) {
  const std::string base = "design-map --model arc-foot --out c.csv --codim2 k.csv ";
  expect_bad_input(base + "--parameter radius", "radius");
  expect_bad_input(base + "--parameter radius", "allowed: m1, m2, r, l1, l2, c, J1, g");
  expect_bad_input(base + "--parameter r,l2:-1,r:2", "names r twice");
  expect_bad_input(base + "--parameter r,l2:x", "weight of l2");
  expect_bad_input(base + "--parameter r --param-min -0.1 --param-max 0.4", "--param-min");
  expect_bad_input(base + "--parameter r,l2:-1,l1:-1 --param-min 0.1 --param-max 0.9", "--param-max");
  expect_bad_input(base + "--parameter m1 --param-min 2 --param-max 1", "--param-min");
  expect_bad_input("design-map --model simplest --parameter r --out c.csv --codim2 k.csv", "allowed: none");
  expect_bad_input(base + "--parameter r --step 0", "--step");
  expect_bad_input(base + "--parameter r --codim2 c.csv", "codim2");
  expect_bad_input(base + "--parameter r --chart k.csv", "chart");
  expect_bad_input(base + "--parameter r --chart-points 1", "--chart-points");
}

}  // namespace
}  // namespace saunter::test
