// The look of the figures: Okabe-Ito colours only, one colour per controller family whatever its
// parameters (so a controller looks the same in every figure), axis labels with units.
#include <set>

#include <gtest/gtest.h>

#include "../../../app/src/detail/plot_style.hpp"

namespace saunter::app::detail {
namespace {

const std::set<std::string> kOkabeIto{"#000000", "#E69F00", "#56B4E9", "#009E73",
                                      "#F0E442", "#0072B2", "#D55E00", "#CC79A7"};

TEST(PlotStyle, AControllerHasOneColourInEveryFigure) {
  EXPECT_EQ(controller_colour("passive"), "#000000");
  EXPECT_EQ(controller_colour("energy:k=2,ref=0.078"), controller_colour("energy:k=1,ref=0.1"));
  EXPECT_EQ(controller_colour("policy:a.json"), controller_colour("policy:data/policies/b.json"));
  EXPECT_NE(controller_colour("energy:k=2"), controller_colour("energy-best"));
  const std::set<std::string> families{controller_colour("passive"), controller_colour("energy:k=2"),
                                       controller_colour("energy-best"), controller_colour("policy:p.json"),
                                       controller_colour("linear:g.json"), controller_colour("torque:0.1")};
  EXPECT_EQ(families.size(), 6u) << "each family its own colour";
  for (const std::string name : {"passive", "energy-best", "policy:x", "torque:1", "someone-elses", "x", "y"})
    EXPECT_TRUE(kOkabeIto.count(controller_colour(name))) << name;
  EXPECT_EQ(controller_colour("someone-elses"), controller_colour("someone-elses"));
  EXPECT_EQ(controller_label("policy:data/policies/arc-foot-ddpg-per.json"), "policy:arc-foot-ddpg-per.json");
  EXPECT_EQ(controller_label("linear:/tmp/gains.json"), "linear:gains.json");
  EXPECT_EQ(controller_label("energy:k=2,ref=0.078"), "energy:k=2,ref=0.078");
}

TEST(PlotStyle, PeriodsAttractorsAndPresetsUseThePalette) {
  for (long p = 1; p <= 64; ++p) EXPECT_TRUE(kOkabeIto.count(period_colour(p))) << p;
  for (long k = 1; k <= 20; ++k) EXPECT_TRUE(kOkabeIto.count(attractor_colour(k))) << k;
  std::set<std::string> first;
  for (long k = 1; k <= kAttractorColours; ++k) first.insert(attractor_colour(k));
  EXPECT_EQ(first.size(), static_cast<std::size_t>(kAttractorColours));
  for (const char* p : {"ddpg", "apex-2", "apex-4", "apex-6", "gaussian:2,ou:1"}) EXPECT_TRUE(kOkabeIto.count(preset_colour(p)));
  EXPECT_EQ(rgb_value("#0072B2"), 0x0072B2);
}

TEST(PlotStyle, AxisLabelsCarryUnits) {
  EXPECT_EQ(axis_label("slope", "arc-foot"), "slope φ [rad]");
  EXPECT_EQ(axis_label("dtheta1", "arc-foot"), "θ̇₁ [rad/s]");
  EXPECT_EQ(axis_label("dtheta", "simplest"), "θ̇ [rad/√(l/g)]");
  EXPECT_EQ(axis_label("t", "simplest"), "time t [√(l/g)]");
  EXPECT_EQ(axis_label("u", "arc-foot"), "hip torque u [N m]");
  EXPECT_EQ(axis_label("something_new", "arc-foot"), "something_new");
}

}  // namespace
}  // namespace saunter::app::detail
