#pragma once
// What the learning tests share: the arc-foot walker and its passive period-1 gaits at 0.078
// (docs/model.md) and 0.12, found by Newton, as the walking environment's start anchors.
#include <vector>

#include "saunter/learn/walking_env.hpp"

namespace saunter::test {

const ModelPtr& arc_foot_model();
const std::vector<learn::StartAnchor>& passive_anchors();
/// The walking MDP on the anchors' slopes (0.07-0.125), short episodes, no fixed starts.
learn::WalkingEnvOptions short_episode_env_options(int max_steps);

}  // namespace saunter::test
