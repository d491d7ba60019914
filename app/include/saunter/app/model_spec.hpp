#pragma once
/// The model and integrator a job walks with, as the user names them: every simulating job takes
/// one (CLI: --model, --params, --rtol, --integrator, --t-max).
#include <optional>
#include <string>

#include "saunter/app/option_spec.hpp"
#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"

namespace saunter::app {

struct ModelSpec {
  /// A built-in model name (io/model_file: model_catalog()); "" (the default): the model the
  /// `params` file names, else arc-foot. A name given beside a file must be the file's model.
  std::string model;
  std::string params;  ///< TOML parameter file overriding the built-in parameters ("": none)
  double rtol = 1e-10;             ///< relative tolerance of the swing-phase integration
  std::string integrator = "fast"; ///< fast (DOP853) | sundials (CVODES)
  std::optional<double> t_max;     ///< longest step duration [s] before "no heel strike" (default: the model's)

  /// The model; throws std::invalid_argument naming the model, the file or the field.
  ModelPtr make() const;
  /// The integrator settings, validated (OptionError on "rtol", "integrator", "t_max").
  IntegratorOptions integrator_options() const;
};

/// --model, --params, --rtol, --integrator, --t-max: the part of every walking job's options.
const OptionSpec<ModelSpec>& model_options_spec();

}  // namespace saunter::app
