#pragma once
/// Walker models by name, with parameters from TOML files (data/models/*.toml).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "saunter/model/walker_model.hpp"

namespace saunter {

/// One parameter of a model, for `saunter models`.
struct ParameterInfo {
  std::string name, unit, meaning;
  double default_value;
};

/// One built-in model.
struct ModelInfo {
  std::string name, description, section;
  std::vector<ParameterInfo> parameters;
};

/// The built-in models: arc-foot (seed Table 1), compass-gait, simplest, rimless.
const std::vector<ModelInfo>& model_catalog();

/// The model `name` with its built-in parameters, or with those of the TOML file `params` (its
/// missing keys take the built-in defaults of `name`), whose `model` must be `name`. Throws
/// std::invalid_argument naming the model, the file or the field on bad input.
ModelPtr make_model(const std::string& name, const std::optional<std::filesystem::path>& params = std::nullopt);

/// The model named by the `model` key of a TOML parameter file.
ModelPtr load_model_file(const std::filesystem::path& params);

}  // namespace saunter
