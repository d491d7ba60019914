#include "saunter/model/parameter_direction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "saunter/util/format.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

[[noreturn]] void refuse(const std::string& text, const std::string& why) {
  throw std::invalid_argument("parameter direction '" + text + "': " + why +
                              " (allowed: NAME or NAME,NAME:WEIGHT,..., e.g. r,l2:-1,l1:-1)");
}

}  // namespace

ParameterDirection ParameterDirection::parse(const std::string& text) {
  ParameterDirection d;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = trim(text.substr(start, comma - start));
    start = comma + 1;
    const std::size_t colon = item.find(':');
    const std::string name = trim(item.substr(0, colon));
    if (name.empty()) refuse(text, "a parameter name is empty");
    double w = 1.0;
    if (colon != std::string::npos) {
      const std::string wt = trim(item.substr(colon + 1));
      try {
        w = parse_double(wt, name);
      } catch (const std::invalid_argument&) {
        refuse(text, "the weight of " + name + " is not a finite number: '" + wt + "'");
      }
    }
    for (const auto& [n, _] : d.weights)
      if (n == name) refuse(text, "names " + name + " twice (each parameter moves once)");
    d.weights.emplace_back(name, w);
  }
  if (d.weights.front().second != 1.0)
    refuse(text, "the first parameter is the one reported, its weight is 1, got " + format_exact(d.weights.front().second));
  return d;
}

std::string ParameterDirection::str() const {
  std::string s;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (i) s += ',';
    s += weights[i].first;
    if (i) s += ':' + format_exact(weights[i].second);
  }
  return s;
}

void ParameterDirection::check_names(const std::vector<std::string>& allowed, const std::string& model_name) const {
  std::string names;
  for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
  if (names.empty()) names = "none";
  if (weights.empty()) throw std::invalid_argument("parameter direction: empty (allowed: " + names + ")");
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const std::string& n = weights[i].first;
    if (std::find(allowed.begin(), allowed.end(), n) == allowed.end())
      throw std::invalid_argument("parameter " + n + ": the " + model_name + " model has no such parameter (allowed: " +
                                  names + ")");
    for (std::size_t j = 0; j < i; ++j)
      if (weights[j].first == n) throw std::invalid_argument("parameter direction: names " + n + " twice");
  }
}

}  // namespace saunter
