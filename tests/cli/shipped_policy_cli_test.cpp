// The shipped policy is what its recorded command trains: the lock-step DDPG run is deterministic
// for its seed, and the best policy comes from the first 5,000 updates, so the same command with
// an update budget (instead of the 10-minute wall-clock budget) reproduces it bit for bit. If a
// change to the learner breaks this, retrain and ship the policy again (data/policies/README.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "test_support.hpp"

namespace saunter::test {
namespace {

using ShippedPolicyCli = Cli;

TEST_F(ShippedPolicyCli, ItsTrainingCommandReproducesItBitForBit) {
  const auto shipped = nlohmann::json::parse(slurp(source_dir() / "data/policies/arc-foot-ddpg-per.json"));
  const auto updates = shipped["training"]["updates"].get<long>();
  ASSERT_EQ(updates, 5000);
  const CliRun r = run("train --budget " + std::to_string(updates) + "-updates --eval-every 2500 --n-step 3 --out p.json --log c.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto mine = nlohmann::json::parse(slurp(dir_ / "p.json"));
  EXPECT_EQ(mine["layers"], shipped["layers"]);
  EXPECT_EQ(mine["input_offset"], shipped["input_offset"]);
  EXPECT_EQ(mine["input_scale"], shipped["input_scale"]);
  EXPECT_EQ(mine["training"]["evaluation"], shipped["training"]["evaluation"]);
}

}  // namespace
}  // namespace saunter::test
