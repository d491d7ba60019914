#include "saunter/util/parse_number.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "saunter/util/option_error.hpp"

namespace saunter {

double parse_double(const std::string& text, const std::string& what) {
  double v = 0.0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, v);
  if (text.empty() || ec != std::errc() || p != e)
    throw OptionError(what, "", "'" + text + "' is not a number");
  if (!std::isfinite(v)) throw OptionError(what, "", "'" + text + "' is not finite");
  return v;
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (true) {
    const std::size_t e = text.find(',', b);
    out.push_back(text.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

std::vector<double> parse_double_list(const std::string& text, const std::string& what) {
  std::vector<double> out;
  for (const std::string& field : split_commas(text)) out.push_back(parse_double(field, what));
  return out;
}

std::map<std::string, double> parse_key_values(const std::string& list, const std::string& what) {
  std::map<std::string, double> kv;
  for (const std::string& item : split_commas(list)) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument(what + ": '" + item + "' is not key=value");
    const std::string key = item.substr(0, eq);
    if (kv.count(key)) throw std::invalid_argument(what + ": " + key + " is given twice");
    kv[key] = parse_double(item.substr(eq + 1), what + " " + key);
  }
  return kv;
}

}  // namespace saunter
