#pragma once
/// CSV with a header row, one observation per row, every double in the shortest form that reads
/// back exactly, written atomically.
#include <filesystem>
#include <string>
#include <vector>

#include "saunter/util/atomic_file.hpp"

namespace saunter {

class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header);
  /// Appends one field (numbers in the shortest form that reads back as the same double; NaN, a
  /// missing value, as an empty field).
  CsvWriter& operator<<(double v);
  CsvWriter& operator<<(long v);
  CsvWriter& operator<<(int v) { return *this << static_cast<long>(v); }
  CsvWriter& operator<<(const std::string& s);
  CsvWriter& operator<<(const char* s) { return *this << std::string(s); }
  /// Ends the row; throws std::logic_error if its field count differs from the header's.
  void end_row();
  /// Renames the finished file into place.
  void commit();

 private:
  void sep();
  AtomicFile file_;
  std::size_t columns_;
  std::size_t field_ = 0;
  char buf_[32];
};

}  // namespace saunter
