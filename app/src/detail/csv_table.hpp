#pragma once
// A CSV file read whole as text (header + rows), for the jobs that read saunter's own outputs back
// (plot): fields are looked up by column name, so columns added later change nothing.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace saunter::app::detail {

class CsvTable {
 public:
  /// Reads `path` (RFC 4180: quoted fields may hold commas, "" and newlines). Throws
  /// std::invalid_argument naming the file if it cannot be read, has no header or a row whose
  /// field count differs from the header's. Holds several times the file's size (memory_estimate).
  static CsvTable read(const std::filesystem::path& path);
  /// What read() is estimated to hold for a file of `file_bytes` [bytes] (measured: 382 MB for a
  /// 48 MB steps CSV, with the text it was parsed from).
  static double memory_estimate(double file_bytes) { return 8.0 * file_bytes; }

  const std::vector<std::string>& header() const { return header_; }
  const std::vector<std::vector<std::string>>& rows() const { return rows_; }
  std::size_t size() const { return rows_.size(); }
  bool has(const std::string& column) const { return index(column).has_value(); }
  std::optional<std::size_t> index(const std::string& column) const;
  /// Field `column` of row `r` ("" if there is no such column).
  const std::string& at(std::size_t r, const std::string& column) const;
  /// The field as a number; nullopt if it is empty or not a finite number.
  std::optional<double> number(std::size_t r, const std::string& column) const;
  /// The distinct non-empty values of `column` in order of first appearance.
  std::vector<std::string> distinct(const std::string& column) const;
  /// Whether some row has a finite number in `column`.
  bool any_number(const std::string& column) const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace saunter::app::detail
