#include "saunter/app/run_inputs.hpp"

#include "saunter/io/run_metadata.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::app {

namespace fs = std::filesystem;

namespace {

std::string after_prefix(const std::string& spec, const std::string& prefix) {
  return spec.rfind(prefix, 0) == 0 ? spec.substr(prefix.size()) : std::string();
}

// The same file under any name: by identity when both exist (links, hard links, "./a" and "a"),
// by the normalised absolute path otherwise.
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  return fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal();
}

}  // namespace

std::string controller_input_file(const std::string& spec) {
  if (std::string f = after_prefix(spec, "linear:"); !f.empty()) return f;
  return after_prefix(spec, "policy:");
}

std::string terrain_input_file(const std::string& spec) { return after_prefix(spec, "file:"); }

void check_output(const std::string& field, const fs::path& path, const std::vector<RunInput>& inputs) {
  check_output_path(field, path);
  // The meta.json written beside it is checked too: its rename would replace a device as well.
  if (auto why = not_replaceable(meta_path_for(path)))
    throw OptionError(field, path.string(), meta_path_for(path).string() + " " + *why);
  for (const RunInput& in : inputs)
    if (same_file(path, in.path))
      throw OptionError(field, path.string(), "is the {" + in.field + "} file of this run; an output may not replace an input");
}

}  // namespace saunter::app
