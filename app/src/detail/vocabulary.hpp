#pragma once
// The project's output vocabulary, shared by the jobs: multiplier columns (mult_re_i, mult_im_i)
// and JSON ({"re", "im"}), section states as {name: value}.
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/io/csv_writer.hpp"
#include "saunter/model/state_vector.hpp"

namespace saunter::app::detail {

inline std::vector<std::string> multiplier_columns(int d) {
  std::vector<std::string> h;
  for (int i = 1; i <= d; ++i) {
    h.push_back("mult_re_" + std::to_string(i));
    h.push_back("mult_im_" + std::to_string(i));
  }
  return h;
}

inline void write_multipliers(CsvWriter& csv, const std::vector<std::complex<double>>& mu, int d) {
  for (int i = 0; i < d; ++i) {
    const std::complex<double> m =
        i < static_cast<int>(mu.size()) ? mu[static_cast<std::size_t>(i)] : std::complex<double>(NAN, NAN);
    csv << m.real() << m.imag();
  }
}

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
