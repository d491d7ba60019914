#pragma once
/// The files a run reads, as its options name them, so that no output of the run replaces one of
/// them (`evaluate p.json --out p.json`, `--out` naming the `--params` file or a controller's policy).
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "saunter/app/option_spec.hpp"

namespace saunter::app {

struct RunInput {
  std::string field;             ///< the option that names it ("params", "controller", "terrain")
  std::filesystem::path path;
};

/// The file a controller spec reads (linear:FILE, policy:FILE), or "" for the other forms.
std::string controller_input_file(const std::string& spec);
/// The file a terrain spec reads (file:PATH), or "".
std::string terrain_input_file(const std::string& spec);

/// check_output_path(field, path), then OptionError(field, path, "is the {input} file of this run")
/// when `path` is one of `inputs` under any name (a link, another spelling, a hard link).
void check_output(const std::string& field, const std::filesystem::path& path, const std::vector<RunInput>& inputs);

/// Every input file `o`'s options name: options of role input and policy, controller specs of role
/// controller (one or a list), and the terrain's file:PATH.
template <class O>
std::vector<RunInput> run_inputs(const OptionSpec<O>& spec, const O& o) {
  std::vector<RunInput> in;
  const auto add = [&](const std::string& field, const std::string& path) {
    if (!path.empty()) in.push_back({field, path});
  };
  for (const auto& f : spec.fields()) {
    std::visit(
        [&](const auto& a) {
          using T = typename std::remove_cvref_t<decltype(a)>::value_type;
          std::vector<std::string> values;
          if constexpr (std::is_same_v<T, std::string>) values.push_back(a.get(o));
          else if constexpr (std::is_same_v<T, std::vector<std::string>>) values = a.get(o);
          for (const std::string& v : values) {
            if (f.role == OptionRole::input || f.role == OptionRole::policy) add(f.field(), v);
            else if (f.role == OptionRole::controller) add(f.field(), controller_input_file(v));
            else if (f.name == "terrain") add(f.field(), terrain_input_file(v));
          }
        },
        f.access);
  }
  return in;
}

}  // namespace saunter::app
