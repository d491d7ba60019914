#pragma once
#include <map>
#include <string>
#include <vector>

namespace saunter {

/// Parses the whole of `text` as a finite double; throws OptionError(what, "", why) otherwise.
double parse_double(const std::string& text, const std::string& what);
/// The comma-separated fields of `text`, empty ones kept ("a,,b" gives three; "" gives one).
std::vector<std::string> split_commas(const std::string& text);
/// Parses a comma-separated list of finite doubles.
std::vector<double> parse_double_list(const std::string& text, const std::string& what);
/// Parses "k1=v1,k2=v2" (finite doubles); a field that is not key=value, or a repeated key, throws
/// std::invalid_argument naming `what`.
std::map<std::string, double> parse_key_values(const std::string& list, const std::string& what);

}  // namespace saunter
