#include "saunter/io/model_file.hpp"

#include "saunter/util/option_error.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include <toml++/toml.h>

#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/model/rimless_wheel.hpp"
#include "saunter/model/simplest_walker.hpp"

namespace saunter {
namespace {

const std::vector<std::string> kNames{"arc-foot", "compass-gait", "simplest", "rimless"};

std::string allowed_names() {
  std::string s;
  for (const auto& n : kNames) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::vector<ParameterInfo> arc_params(const ArcFootParameters& p) {
  return {{"m1", "kg", "leg mass (at the leg centre of mass)", p.m1},
          {"m2", "kg", "hip point mass", p.m2},
          {"r", "m", "foot arc radius (0: point foot)", p.r},
          {"l1", "m", "leg centre of mass to arc centre", p.l1},
          {"l2", "m", "hip to arc centre (= l1 + c)", p.l2},
          {"c", "m", "hip to leg centre of mass", p.c},
          {"J1", "kg m^2", "leg inertia about its centre of mass", p.J1},
          {"g", "m/s^2", "gravity", p.g}};
}

// Reads the [parameters] table into `fields`, rejecting unknown keys and non-numbers.
void read_parameters(const toml::table& tbl, const std::filesystem::path& file,
                     std::map<std::string, double*>& fields) {
  const toml::node* node = tbl.get("parameters");
  if (!node) return;
  const toml::table* params = node->as_table();
  if (!params) throw std::invalid_argument(file.string() + ": 'parameters' must be a table");
  for (const auto& [key, value] : *params) {
    const std::string k(key.str());
    auto it = fields.find(k);
    if (it == fields.end()) {
      std::string allowed;
      for (const auto& [name, _] : fields) allowed += (allowed.empty() ? "" : ", ") + name;
      throw std::invalid_argument(file.string() + ": unknown parameter '" + k + "' (allowed: " + allowed + ")");
    }
    const auto v = value.value<double>();
    if (!v) throw std::invalid_argument(file.string() + ": parameter " + k + " must be a number");
    *it->second = *v;
  }
}

ModelPtr build(const std::string& name, const toml::table* tbl, const std::filesystem::path& file) {
  const auto wrap = [&](auto&& fn) -> ModelPtr {
    try {
      return fn();
    } catch (const std::invalid_argument& e) {
      if (file.empty()) throw;
      throw std::invalid_argument(file.string() + ": " + e.what());
    }
  };
  if (name == "arc-foot" || name == "compass-gait") {
    ArcFootParameters p = name == "arc-foot" ? ArcFootParameters::seed_table1() : ArcFootParameters::compass_gait();
    if (tbl) {
      std::map<std::string, double*> f{{"m1", &p.m1}, {"m2", &p.m2}, {"r", &p.r},   {"l1", &p.l1},
                                       {"l2", &p.l2}, {"c", &p.c},   {"J1", &p.J1}, {"g", &p.g}};
      read_parameters(*tbl, file, f);
    }
    return wrap([&] { return std::make_shared<ArcFootBiped>(p, name); });
  }
  if (name == "rimless") {
    RimlessWheelParameters p;
    if (tbl) {
      std::map<std::string, double*> f{{"l", &p.l}, {"alpha", &p.alpha}, {"g", &p.g}};
      read_parameters(*tbl, file, f);
    }
    return wrap([&] { return std::make_shared<RimlessWheel>(p); });
  }
  if (name == "simplest") {
    if (tbl && tbl->get("parameters"))
      throw std::invalid_argument(file.string() + ": the simplest walker has no parameters (g = l = 1; the slope is set per run)");
    return std::make_shared<SimplestWalker>();
  }
  throw OptionError("model", name, "allowed models are " + allowed_names());
}

toml::table parse_file(const std::filesystem::path& file) {
  // toml++ reads a directory as an empty document, whose error would be the missing 'model' key.
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw std::invalid_argument("parameter file " + file.string() + ": is a directory, not a TOML file");
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw std::invalid_argument("parameter file " + file.string() + ": " + std::string(e.description()) +
                                " (line " + std::to_string(src.begin.line) + ")");
  }
}

std::string file_model_name(const toml::table& tbl, const std::filesystem::path& file) {
  // A key beside `model` is a parameter outside its table (`m1 = -1.0` above [parameters]) or a
  // misspelling: either would be ignored and the built-in value used, so it is refused.
  for (const auto& [key, value] : tbl) {
    const std::string k(key.str());
    if (k == "model" || k == "parameters") continue;
    throw std::invalid_argument("parameter file " + file.string() + ": unknown top-level key '" + k +
                                "' (allowed: model and the table [parameters], which holds the parameters)");
  }
  const auto m = tbl["model"].value<std::string>();
  if (!m) throw std::invalid_argument("parameter file " + file.string() + ": missing string key 'model' (one of " + allowed_names() + ")");
  if (std::find(std::begin(kNames), std::end(kNames), *m) == std::end(kNames))
    throw std::invalid_argument("parameter file " + file.string() + ": model '" + *m + "' is not one of " + allowed_names());
  return *m;
}

}  // namespace

const std::vector<ModelInfo>& model_catalog() {
  static const std::vector<ModelInfo> cat{
      {"arc-foot", "the seed's quasi-passive biped with arc feet and a hip actuator (Table 1)",
       "theta1, dtheta1, dtheta2", arc_params(ArcFootParameters::seed_table1())},
      {"compass-gait", "point-foot compass gait of Goswami, Thuilot and Espiau (arc-foot with r = 0, J1 = 0)",
       "theta1, dtheta1, dtheta2", arc_params(ArcFootParameters::compass_gait())},
      {"simplest", "Garcia et al. (1998) simplest walking model, scaled g = l = 1, passive only",
       "theta, dtheta", {}},
      {"rimless", "rimless wheel with a point mass at the hub, passive only", "omega",
       {{"l", "m", "spoke length", RimlessWheelParameters{}.l},
        {"alpha", "rad", "half angle between spokes", RimlessWheelParameters{}.alpha},
        {"g", "m/s^2", "gravity", RimlessWheelParameters{}.g}}},
  };
  return cat;
}

ModelPtr make_model(const std::string& name, const std::optional<std::filesystem::path>& params) {
  if (!params) return build(name, nullptr, {});
  const toml::table tbl = parse_file(*params);
  const std::string file_name = file_model_name(tbl, *params);
  // Exactly the named model: the compass gait is the arc-foot walker with r = 0, but a file of one
  // under the other's name would silently walk a walker the user did not name.
  if (file_name != name)
    throw std::invalid_argument("parameter file " + params->string() + " is for model '" + file_name +
                                "', not '" + name + "' (leave out the model to walk the file's)");
  return build(file_name, &tbl, *params);
}

ModelPtr load_model_file(const std::filesystem::path& params) {
  const toml::table tbl = parse_file(params);
  return build(file_model_name(tbl, params), &tbl, params);
}

}  // namespace saunter
