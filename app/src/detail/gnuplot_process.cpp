#include "gnuplot_process.hpp"

#include <cstdlib>
#include <regex>
#include <sstream>

namespace saunter::app::detail {

std::optional<std::filesystem::path> find_gnuplot() {
  if (const char* env = std::getenv("SAUNTER_GNUPLOT"); env && *env) return find_executable(env);
  return find_executable("gnuplot");
}

std::string gnuplot_error_line(const std::string& errors) {
  static const std::regex located(R"(line [0-9]+:)");
  std::stringstream ss(errors);
  std::string line, first, warning;
  while (std::getline(ss, line)) {
    const bool is_warning = line.find("warning:") != std::string::npos || line.rfind("Warning:", 0) == 0;
    if (std::regex_search(line, located) && !is_warning) return line;
    if (is_warning && warning.empty()) warning = line;
    if (!is_warning && first.empty() && line.find_first_not_of(" \t^") != std::string::npos) first = line;
  }
  return !first.empty() ? first : !warning.empty() ? warning : "(no message)";
}

}  // namespace saunter::app::detail
