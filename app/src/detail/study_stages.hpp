#pragma once
// The study's stages in order (continuation, orbit, walks, basins, basin_sweep, compare,
// learning, terrain), each a job run by the StudyPipeline into its folder.
#include <string>
#include <vector>

#include "study_pipeline.hpp"
#include "study_report.hpp"
#include "saunter/app/training_spec.hpp"

namespace saunter::app::detail {

/// What every stage reads.
struct StudyPlan {
  const StudyOptions& options;
  const RunContext& ctx;
  std::vector<StudyController> controllers;
  std::string policy_id;  ///< a hash of the policy file's content ("" without a policy)
};

/// Runs every stage not already done; false if one was stopped (r.interrupted_note says where).
bool run_study_stages(StudyPipeline& p, const StudyPlan& plan, StudyResult& r);

/// The runs' common settings as an Ape-X spec (lockstep is refused for DDPG, which always runs
/// so), to check them and to name them in the stage's identity.
TrainingSpec learning_template(const TrainingSpec& t);

}  // namespace saunter::app::detail
