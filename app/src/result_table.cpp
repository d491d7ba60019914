#include "saunter/app/result_table.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>

#include "saunter/io/csv_writer.hpp"

namespace saunter::app {

void ResultTable::add_states(const std::vector<std::string>& names, const std::vector<StateVector>& rows) {
  for (std::size_t j = 0; j < names.size(); ++j) {
    std::vector<double> c(rows.size(), NAN);
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (static_cast<Eigen::Index>(j) < rows[i].size()) c[i] = rows[i][static_cast<Eigen::Index>(j)];
    add(names[j], std::move(c));
  }
}

void ResultTable::add_multipliers(const std::vector<std::vector<std::complex<double>>>& rows, int d) {
  for (int k = 0; k < d; ++k) {
    std::vector<double> re(rows.size(), NAN), im(rows.size(), NAN);
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (k < static_cast<int>(rows[i].size())) {
        re[i] = rows[i][static_cast<std::size_t>(k)].real();
        im[i] = rows[i][static_cast<std::size_t>(k)].imag();
      }
    add("mult_re_" + std::to_string(k + 1), std::move(re));
    add("mult_im_" + std::to_string(k + 1), std::move(im));
  }
}

const ResultTable::Column& ResultTable::column(const std::string& name) const {
  for (const auto& c : columns_)
    if (c.name == name) return c;
  throw std::logic_error("ResultTable: no column " + name);
}

nlohmann::json ResultTable::row_json(std::size_t i, const std::vector<std::string>& names) const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& name : names) {
    const Column* c = &column(name);
    std::visit(
        [&](const auto& v) {
          using T = typename std::decay_t<decltype(v)>::value_type;
          if constexpr (std::is_same_v<T, std::optional<bool>>) j[name] = v[i] ? nlohmann::json(*v[i]) : nlohmann::json(nullptr);
          else j[name] = static_cast<T>(v[i]);
        },
        c->values);
  }
  return j;
}

std::size_t ResultTable::rows() const {
  return columns_.empty() ? 0 : std::visit([](const auto& v) { return v.size(); }, columns_.front().values);
}

namespace {

// The table written to a temporary file beside `path`; committing the writer renames it.
std::unique_ptr<CsvWriter> write_rows(const ResultTable& t, const std::filesystem::path& path) {
  const std::size_t n = t.rows();
  std::vector<std::string> header;
  for (const auto& c : t.columns()) {
    if (std::visit([](const auto& v) { return v.size(); }, c.values) != n)
      throw std::logic_error("ResultTable: column " + c.name + " differs in length from the first");
    header.push_back(c.name);
  }
  auto csv = std::make_unique<CsvWriter>(path, header);
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& c : t.columns())
      std::visit(
          [&](const auto& v) {
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, std::vector<bool>>) *csv << (v[i] ? "true" : "false");
            else if constexpr (std::is_same_v<V, std::vector<std::optional<bool>>>) *csv << (!v[i] ? "" : *v[i] ? "true" : "false");
            else *csv << v[i];
          },
          c.values);
    csv->end_row();
  }
  return csv;
}

}  // namespace

void ResultTable::write_csv(const std::filesystem::path& path) const { write_rows(*this, path)->commit(); }

void ResultTable::write_csvs(const std::vector<std::pair<const ResultTable*, std::filesystem::path>>& files) {
  std::vector<std::unique_ptr<CsvWriter>> written;
  for (const auto& [table, path] : files) written.push_back(write_rows(*table, path));
  for (auto& w : written) w->commit();
}

}  // namespace saunter::app
