#include "saunter/app/models_job.hpp"

#include <iomanip>

namespace saunter::app {

const OptionSpec<ModelsOptions>& models_options_spec() {
  static const OptionSpec<ModelsOptions> spec;
  return spec;
}

ModelsResult run_models(const ModelsOptions& options, const RunContext&) {
  options.validate();
  ModelsResult r;
  r.models = model_catalog();
  return r;
}

nlohmann::json ModelsResult::json() const {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& m : models) {
    nlohmann::json params = nlohmann::json::array();
    for (const auto& p : m.parameters)
      params.push_back({{"name", p.name}, {"default", p.default_value}, {"unit", p.unit}, {"meaning", p.meaning}});
    j.push_back({{"name", m.name}, {"description", m.description}, {"section", m.section}, {"parameters", params}});
  }
  return j;
}

void ModelsResult::report(std::ostream& os) const {
  for (const auto& m : models) {
    os << m.name << ": " << m.description << "\n  section state: " << m.section << "\n";
    for (const auto& p : m.parameters)
      os << "  " << std::left << std::setw(4) << p.name << " = " << std::setw(12) << p.default_value << std::setw(8)
         << p.unit << p.meaning << "\n";
  }
  os << "Angles are in radians; --params FILE (TOML, see data/models/) overrides parameters.\n";
}

}  // namespace saunter::app
