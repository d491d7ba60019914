// The shipped policy is what its recorded command trains: the lock-step DDPG run is deterministic
// for its seed, and the best policy comes from the first 15,000 updates, so the same command with
// an update budget (instead of the 10-minute wall-clock budget) reproduces it bit for bit. If a
// change to the learner breaks this, retrain and ship the policy again (data/policies/README.md).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "saunter/util/format.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

using ShippedPolicyCli = Cli;

// Within the build that trained it (the same compiler, flags and -march, recorded in the policy's
// training record) the command reproduces the network bit for bit. Another build rounds the
// float products differently and training, being chaotic, amplifies that: what is promised there
// is the same architecture and input normalisation (to rounding) and a complete training record.
TEST_F(ShippedPolicyCli, ItsTrainingCommandReproducesIt) {
  const auto shipped = nlohmann::json::parse(slurp(source_dir() / "data/policies/arc-foot-ddpg-per.json"));
  const auto updates = shipped["training"]["updates"].get<long>();
  ASSERT_LE(updates, 40000);  // keeps this test short
  const auto seed = shipped["training"]["seed"].get<long>();
  // The actor step and the target rate it was trained with, as the record has them (the defaults
  // have changed since: 2e-5 and 1.5e-4).
  const auto& par = shipped["training"]["parameters"];
  const CliRun r = run("train --seed " + std::to_string(seed) + " --budget " + std::to_string(updates) +
                       "-updates --eval-every 2500 --n-step 3 --actor-lr " + format_exact(par["actor_lr"].get<double>()) +
                       " --tau " + format_exact(par["tau"].get<double>()) + " --out p.json --log c.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto mine = nlohmann::json::parse(slurp(dir_ / "p.json"));
  ASSERT_EQ(mine["layers"].size(), shipped["layers"].size());
  for (std::size_t i = 0; i < mine["layers"].size(); ++i) {
    EXPECT_EQ(mine["layers"][i]["weights"].size(), shipped["layers"][i]["weights"].size()) << "layer " << i;
    EXPECT_EQ(mine["layers"][i]["bias"].size(), shipped["layers"][i]["bias"].size()) << "layer " << i;
  }
  const auto offset = mine["input_offset"].get<std::vector<double>>(), scale = mine["input_scale"].get<std::vector<double>>();
  const auto offset0 = shipped["input_offset"].get<std::vector<double>>(), scale0 = shipped["input_scale"].get<std::vector<double>>();
  ASSERT_EQ(offset.size(), offset0.size());
  ASSERT_EQ(scale.size(), scale0.size());
  for (std::size_t i = 0; i < offset.size(); ++i) {
    EXPECT_NEAR(offset[i], offset0[i], 1e-12 * (1 + std::abs(offset0[i])));
    EXPECT_NEAR(scale[i], scale0[i], 1e-12 * (1 + std::abs(scale0[i])));
  }
  EXPECT_TRUE(mine["training"]["evaluation"].contains("success_rate")) << mine["training"]["evaluation"];
  // Which evaluation scored best (the policy's "updates") is the training's outcome, so it too is
  // promised only within the build.
  if (mine["training"]["build"] != shipped["training"]["build"])
    GTEST_SKIP() << "built by " << mine["training"]["build"] << ", trained by " << shipped["training"]["build"]
                 << ": bit-for-bit equality is promised only within one build";
  EXPECT_EQ(mine["training"]["updates"], shipped["training"]["updates"]);
  EXPECT_EQ(mine["layers"], shipped["layers"]);
  EXPECT_EQ(mine["input_offset"], shipped["input_offset"]);
  EXPECT_EQ(mine["input_scale"], shipped["input_scale"]);
  EXPECT_EQ(mine["training"]["evaluation"], shipped["training"]["evaluation"]);
}

}  // namespace
}  // namespace saunter::test
