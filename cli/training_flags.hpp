#pragma once
// The flags of a training run, shared by `saunter train` and `saunter learning-study`.
#include <CLI/CLI.hpp>

#include "saunter/app/training_spec.hpp"

namespace saunter::cli {

void add_training_flags(CLI::App& app, app::TrainingSpec& t);

}  // namespace saunter::cli
