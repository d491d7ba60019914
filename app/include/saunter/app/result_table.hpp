#pragma once
/// One table of a job's result, column by column: the columns its CSV holds, in order, named once.
/// The job's CSV writer and Python's arrays (and DataFrames) both read it, so a column is named and
/// computed in one place (the multiplier columns mult_re_k, mult_im_k among them).
#include <complex>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/model/state_vector.hpp"

namespace saunter::app {

class ResultTable {
 public:
  /// Numbers (NaN: a missing value, an empty CSV field), whole numbers, text, booleans (CSV:
  /// true / false), and booleans that do not apply to every row (CSV: true / false / empty; JSON:
  /// null; Python: False where empty).
  using Values = std::variant<std::vector<double>, std::vector<long>, std::vector<std::string>, std::vector<bool>,
                              std::vector<std::optional<bool>>>;
  struct Column {
    std::string name;
    Values values;
  };

  void add(std::string name, std::vector<double> v) { columns_.push_back({std::move(name), std::move(v)}); }
  void add(std::string name, std::vector<long> v) { columns_.push_back({std::move(name), std::move(v)}); }
  void add(std::string name, std::vector<std::string> v) { columns_.push_back({std::move(name), std::move(v)}); }
  void add(std::string name, std::vector<bool> v) { columns_.push_back({std::move(name), std::move(v)}); }
  void add(std::string name, std::vector<std::optional<bool>> v) { columns_.push_back({std::move(name), std::move(v)}); }
  /// One column per coordinate `names[j]`; NaN where a row has no value (a shorter or empty state).
  void add_states(const std::vector<std::string>& names, const std::vector<StateVector>& rows);
  /// mult_re_k, mult_im_k for k = 1..d; NaN where a row has fewer multipliers.
  void add_multipliers(const std::vector<std::vector<std::complex<double>>>& rows, int d);

  /// A column of another table, as it is (a table made of some columns of another).
  void add(Column c) { columns_.push_back(std::move(c)); }

  const std::vector<Column>& columns() const { return columns_; }
  /// The column `name`; throws std::logic_error if there is none (our bug).
  const Column& column(const std::string& name) const;
  /// Row `i` as a JSON object of the columns `names` (NaN as null), for a job's JSON document.
  nlohmann::json row_json(std::size_t i, const std::vector<std::string>& names) const;
  std::size_t rows() const;
  /// The CSV (header, then one line per row; every double with the digits that read back exactly),
  /// written atomically. Throws std::logic_error if the columns differ in length.
  void write_csv(const std::filesystem::path& path) const;
  /// Several tables of one run: every file is written before any is renamed into place, so a
  /// failed write leaves the earlier set as it was.
  static void write_csvs(const std::vector<std::pair<const ResultTable*, std::filesystem::path>>& files);

 private:
  std::vector<Column> columns_;
};

}  // namespace saunter::app
