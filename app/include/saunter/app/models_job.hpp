#pragma once
/// Job `models`: the built-in walker models with their parameters, defaults, units and meaning.
#include <ostream>
#include <vector>

#include "saunter/app/job_result.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/io/model_file.hpp"

namespace saunter::app {

/// `models` takes no options; the struct is there so that it is a job like the others.
struct ModelsOptions {
  void validate() const {}
};

/// The options of `models` (none), for every front end.
const OptionSpec<ModelsOptions>& models_options_spec();

class ModelsResult final : public JobResult {
 public:
  std::vector<ModelInfo> models;

  void write_files() const override {}  ///< nothing: the catalogue is printed
  /// [{name, description, section, parameters: [{name, default, unit, meaning}]}], what
  /// `saunter models --json` prints and saunter.models() returns.
  nlohmann::json json() const override;
  /// One block per model, a line per parameter.
  void report(std::ostream& os) const override;
};

ModelsResult run_models(const ModelsOptions& options, const RunContext& ctx);

}  // namespace saunter::app
