#pragma once
// The project's output vocabulary in JSON, shared by the jobs: multipliers as {"re", "im"}, section
// states as {name: value} (the CSV columns are app::ResultTable's).
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/model/state_vector.hpp"

namespace saunter::app::detail {

inline nlohmann::json multipliers_json(const std::vector<std::complex<double>>& mu) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& m : mu) j.push_back({{"re", m.real()}, {"im", m.imag()}});
  return j;
}

inline nlohmann::json section_json(const StateVector& s, const std::vector<std::string>& names) {
  nlohmann::json j;
  for (Eigen::Index i = 0; i < s.size(); ++i) j[names[static_cast<std::size_t>(i)]] = s[i];
  return j;
}

inline std::vector<double> to_vector(const StateVector& s) { return std::vector<double>(s.data(), s.data() + s.size()); }

}  // namespace saunter::app::detail
