#include "learn/learn_fixtures.hpp"

#include <gtest/gtest.h>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/sim/step_map.hpp"
#include "test_support.hpp"

namespace saunter::test {

const ModelPtr& arc_foot_model() {
  static const ModelPtr m = std::make_shared<ArcFootBiped>(ArcFootParameters{});
  return m;
}

const std::vector<learn::StartAnchor>& passive_anchors() {
  static const std::vector<learn::StartAnchor> a = [] {
    StepMap map(arc_foot_model());
    PassiveController passive;
    std::vector<learn::StartAnchor> out;
    for (double slope : {0.078, 0.12}) {
      const auto fp = analysis::find_fixed_point(map, vec({0.39946, -1.63313, 1.75185}), slope, passive);
      EXPECT_TRUE(fp.converged()) << slope;
      out.push_back({slope, fp.state});
    }
    return out;
  }();
  return a;
}

learn::WalkingEnvOptions short_episode_env_options(int max_steps) {
  learn::WalkingEnvOptions o;
  o.slope_min = 0.07;
  o.slope_max = 0.125;
  o.max_steps = max_steps;
  o.fixed_start_probability = 0.0;
  return o;
}

}  // namespace saunter::test
