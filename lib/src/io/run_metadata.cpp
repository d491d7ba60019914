#include "saunter/io/run_metadata.hpp"

#include "saunter/control/controller.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/model/walker_model.hpp"
#include "saunter/sim/integrator_options.hpp"
#include "saunter/sim/simd_target.hpp"

#ifndef SAUNTER_VERSION
#error "SAUNTER_VERSION must be defined by the build"
#endif

namespace saunter {

const char* saunter_version() { return SAUNTER_VERSION; }
const char* saunter_build() { return SAUNTER_BUILD; }
std::string saunter_simd() { return describe_simd(); }

nlohmann::json run_identity(const WalkerModel& model, const Controller& controller, const IntegratorOptions& integrator) {
  nlohmann::json j;
  j["model"] = {{"name", model.name()}, {"parameters", model.parameters_json()}};
  j["controller"] = controller.describe();
  j["controller"]["name"] = controller.name();
  j["integrator"] = {{"kind", to_string(integrator.kind)},
                     {"rtol", integrator.rtol},
                     {"atol", integrator.atol},
                     {"t_max", integrator.t_max.value_or(model.default_t_max())},
                     {"min_hip_height", integrator.min_hip_height.value_or(model.default_min_hip_height())}};
  return j;
}

nlohmann::json make_run_metadata(const std::string& command_line, const WalkerModel& model,
                                 const Controller& controller, const IntegratorOptions& integrator,
                                 std::optional<unsigned long long> seed) {
  nlohmann::json j = run_identity(model, controller, integrator);
  j["command_line"] = command_line;
  j["version"] = saunter_version();
  j["build"] = saunter_build();
  j["simd"] = std::string(to_string(active_simd_target()));  // the ensemble's kernels (SimdTarget)
  j["seed"] = seed ? nlohmann::json(*seed) : nlohmann::json(nullptr);
  j["units"] = "SI (scaled for the simplest walker); angles in radians";
  return j;
}

std::filesystem::path meta_path_for(const std::filesystem::path& csv) {
  std::filesystem::path p = csv;
  p.replace_extension(".meta.json");
  return p;
}

void write_metadata_beside(const std::filesystem::path& csv, nlohmann::json meta, const std::string& kind) {
  meta["file"] = csv.filename().string();
  meta["kind"] = kind;
  write_file_atomically(meta_path_for(csv), meta.dump(2) + "\n");
}

}  // namespace saunter
