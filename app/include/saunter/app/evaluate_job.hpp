#pragma once
/// Job `evaluate`: a policy (or any controller) on the fixed evaluation set (docs/learning.md):
/// per-case CSV and a summary of success by slope and from Table 3 states a and b.
#include <string>

#include "saunter/analysis/policy_evaluation.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/model_spec.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/result_table.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/terrain_settings.hpp"

namespace saunter::app {

struct EvaluateOptions {
  /// model "" means: the policy's model (for a controller, as everywhere: the --params file's
  /// model, else arc-foot); a model named here must be the policy's.
  ModelSpec model;
  std::string policy;       ///< policy JSON file (docs/policy-format.md) ...
  std::string controller;   ///< ... or a controller spec: exactly one of the two
  analysis::EvaluationSetOptions set;
  /// Cases walked together on SIMD lanes (0: auto; 1: one at a time, the scalar reference); only
  /// where the model, controller and integrator allow (analysis::evaluate).
  int lanes = 0;
  std::string out = "evaluation.csv";  ///< one row per case
  /// Rough terrain (default flat): case i walks its own slope stream, the terrain's mean the case's
  /// slope unless given; success is then walking all steps.
  TerrainSettings terrain;

  /// Every option's range and how they combine (OptionError naming the field); runs nothing.
  void validate() const;
};

/// The options of `evaluate`, for every front end.
const OptionSpec<EvaluateOptions>& evaluate_options_spec();

class EvaluateResult final : public JobResult {
 public:
  EvaluateOptions options;
  ModelPtr model;
  std::string controller;
  analysis::EvaluationSet set;
  analysis::EvaluationReport report_data;
  int threads = 0;
  nlohmann::json meta;

  nlohmann::json options_json() const;
  nlohmann::json summary_json() const;
  /// The CSV's columns: one row per case.
  ResultTable table() const;
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

EvaluateResult run_evaluate(const EvaluateOptions& options, const RunContext& ctx);

}  // namespace saunter::app
