#include "saunter/util/output_path.hpp"

#include <unistd.h>

#include "saunter/util/option_error.hpp"

namespace saunter {

namespace fs = std::filesystem;

void check_output_path(const std::string& field, const fs::path& path) {
  if (path.empty()) throw OptionError(field, "", "must name a file");
  const std::string p = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw OptionError(field, p, "is a directory");
  const fs::path dir = path.parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) throw OptionError(field, p, "directory " + dir.string() + " does not exist");
  if (::access(dir.empty() ? "." : dir.c_str(), W_OK | X_OK) != 0)
    throw OptionError(field, p, "directory " + (dir.empty() ? std::string(".") : dir.string()) + " is not writable");
  if (fs::exists(path, ec) && ::access(path.c_str(), W_OK) != 0) throw OptionError(field, p, "the file is not writable");
}

void check_distinct_outputs(const std::string& field_a, const fs::path& a, const std::string& field_b, const fs::path& b) {
  if (a.lexically_normal() == b.lexically_normal())
    throw OptionError(field_b, b.string(), "must differ from {" + field_a + "}");
}

fs::path sibling_path(const fs::path& path, const std::string& suffix) {
  fs::path s = path.parent_path() / path.stem();
  s += suffix;
  return s;
}

}  // namespace saunter
