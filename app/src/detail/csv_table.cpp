#include "csv_table.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace saunter::app::detail {

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::invalid_argument(path.string() + ": cannot be read: " + std::strerror(errno));
  std::string text(static_cast<std::size_t>(in.tellg()), '\0');  // one copy of the file, not two
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (!in) throw std::invalid_argument(path.string() + ": cannot be read: " + std::strerror(errno));

  CsvTable t;
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, pending = false;  // pending: a record has begun (even with one empty field)
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
      pending = true;
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
      pending = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (pending || !field.empty()) {
        record.push_back(std::move(field));
        records.push_back(std::move(record));
      }
      field.clear();
      record.clear();
      pending = false;
    } else {
      field += c;
      pending = true;
    }
  }
  if (quoted) throw std::invalid_argument(path.string() + ": a quoted field is not closed");
  if (pending || !field.empty()) {
    record.push_back(std::move(field));
    records.push_back(std::move(record));
  }
  if (records.empty()) throw std::invalid_argument(path.string() + ": is empty (a CSV with a header row is expected)");
  t.header_ = std::move(records.front());
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != t.header_.size())
      throw std::invalid_argument(path.string() + ": row " + std::to_string(r) + " has " +
                                  std::to_string(records[r].size()) + " fields, the header " +
                                  std::to_string(t.header_.size()));
    t.rows_.push_back(std::move(records[r]));
  }
  return t;
}

std::optional<std::size_t> CsvTable::index(const std::string& column) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == column) return i;
  return std::nullopt;
}

const std::string& CsvTable::at(std::size_t r, const std::string& column) const {
  static const std::string none;
  const auto i = index(column);
  return i ? rows_.at(r)[*i] : none;
}

std::optional<double> CsvTable::number(std::size_t r, const std::string& column) const {
  const std::string& s = at(r, column);
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<std::string> CsvTable::distinct(const std::string& column) const {
  std::vector<std::string> out;
  const auto i = index(column);
  if (!i) return out;
  for (const auto& row : rows_) {
    const std::string& v = row[*i];
    if (!v.empty() && std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  return out;
}

bool CsvTable::any_number(const std::string& column) const {
  for (std::size_t r = 0; r < rows_.size(); ++r)
    if (number(r, column)) return true;
  return false;
}

}  // namespace saunter::app::detail
