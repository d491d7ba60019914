#pragma once
#include <string>
#include <vector>

namespace saunter {

/// Parses the whole of `text` as a finite double; throws OptionError(what, "", why) otherwise.
double parse_double(const std::string& text, const std::string& what);
/// Parses a comma-separated list of finite doubles.
std::vector<double> parse_double_list(const std::string& text, const std::string& what);

}  // namespace saunter
