// The Monte Carlo walks of the mean first-passage time: every walk's outcome is the same for 1 and 2
// threads and any grouping; the SIMD lanes walk as the scalar step map does; no roughness, no fall
// from a stable gait; a stopped run keeps a prefix of the walks.
#include "saunter/analysis/metastability_walks.hpp"

#include <gtest/gtest.h>

#include "saunter/control/passive_controller.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/util/option_error.hpp"
#include "test_support.hpp"

namespace saunter::analysis {
namespace {

using test::kArcGait;

std::vector<FirstPassage> run(const Terrain& t, long walks, long cap, int threads, int lanes) {
  MetastabilityWalkOptions o;
  o.walks = walks, o.max_steps = cap, o.threads = threads, o.lanes = lanes, o.seed = 4;
  return metastability_walks(make_model("arc-foot"), {}, PassiveController{}, kArcGait, t, 0.078, o);
}

bool same(const std::vector<FirstPassage>& a, const std::vector<FirstPassage>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].steps != b[i].steps || a[i].fell != b[i].fell || a[i].reason != b[i].reason) return false;
  return true;
}

TEST(MetastabilityWalks, EveryWalkIsTheSameForAnySplit) {
  const Terrain t = Terrain::parse("normal:sd=0.035").resolve(0.078);
  const auto scalar1 = run(t, 40, 200, 1, 1), scalar2 = run(t, 40, 200, 2, 1);
  EXPECT_TRUE(same(scalar1, scalar2));
  long falls = 0;
  for (const auto& w : scalar1) falls += w.fell;
  EXPECT_GT(falls, 0);  // the roughness is large enough to matter
  EXPECT_LT(falls, 40);
  if (simd_lane_width() == 0) GTEST_SKIP() << "no SIMD lanes on this processor";
  const auto lanes1 = run(t, 40, 200, 1, 0), lanes2 = run(t, 40, 200, 2, 0);
  EXPECT_TRUE(same(lanes1, lanes2));
  // The lanes step as the scalar map to 1e-10 per step: the same falls at the same steps.
  EXPECT_TRUE(same(lanes1, scalar1));
}

TEST(MetastabilityWalks, NoRoughnessNoFallFromTheStableGait) {
  const auto w = run(Terrain::parse("normal:sd=0").resolve(0.078), 8, 300, 2, 0);
  ASSERT_EQ(w.size(), 8u);
  for (const auto& x : w) {
    EXPECT_FALSE(x.fell);
    EXPECT_EQ(x.steps, 300);
  }
  // A roughness far beyond the gait's basin: every walk falls within a few steps.
  for (const auto& x : run(Terrain::parse("normal:sd=0.2").resolve(0.078), 8, 300, 2, 0)) {
    EXPECT_TRUE(x.fell);
    EXPECT_LT(x.steps, 20);
  }
}

TEST(MetastabilityWalks, AStoppedRunKeepsAPrefixAndOptionsAreChecked) {
  std::atomic<bool> stop{true};
  MetastabilityWalkOptions o;
  o.walks = 100, o.max_steps = 10, o.threads = 1;
  MetastabilityWalkHooks h;
  h.stop = &stop;
  EXPECT_TRUE(metastability_walks(make_model("arc-foot"), {}, PassiveController{}, kArcGait,
                                  Terrain::parse("normal:sd=0.01").resolve(0.078), 0.078, o, h)
                  .empty());
  o.walks = 0;
  EXPECT_THROW(o.validate(), OptionError);
  o.walks = 1, o.max_steps = 0;
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace saunter::analysis
