// saunter models: the built-in models with their parameters, defaults and units.
#include <iomanip>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "saunter/io/model_file.hpp"

namespace saunter::cli {

Command add_models(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  app.add_flag("--json", *json, "print one JSON document");
  return {[json] {
            const auto& cat = model_catalog();
            if (*json) {
              nlohmann::json j = nlohmann::json::array();
              for (const auto& m : cat) {
                nlohmann::json params = nlohmann::json::array();
                for (const auto& p : m.parameters)
                  params.push_back({{"name", p.name}, {"default", p.default_value}, {"unit", p.unit}, {"meaning", p.meaning}});
                j.push_back({{"name", m.name}, {"description", m.description}, {"section", m.section}, {"parameters", params}});
              }
              std::cout << j.dump(2) << "\n";
              return 0;
            }
            for (const auto& m : cat) {
              std::cout << m.name << ": " << m.description << "\n  section state: " << m.section << "\n";
              for (const auto& p : m.parameters)
                std::cout << "  " << std::left << std::setw(4) << p.name << " = " << std::setw(12) << p.default_value
                          << std::setw(8) << p.unit << p.meaning << "\n";
            }
            std::cout << "Angles are in radians; --params FILE (TOML, see data/models/) overrides parameters.\n";
            return 0;
          },
          {}};
}

}  // namespace saunter::cli
