#include "saunter/io/csv_writer.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "saunter/util/format.hpp"

namespace saunter {

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : file_(path), columns_(header.size()) {
  for (const auto& h : header) *this << h;
  end_row();
}

void CsvWriter::sep() {
  if (field_++ > 0) file_.stream() << ',';
}

CsvWriter& CsvWriter::operator<<(double v) {
  sep();
  if (std::isnan(v)) return *this;  // a missing value is an empty field (pandas reads it as NaN)
  file_.stream().write(buf_, static_cast<std::streamsize>(write_shortest(v, buf_, sizeof buf_)));
  return *this;
}

CsvWriter& CsvWriter::operator<<(long v) {
  sep();
  file_.stream() << v;
  return *this;
}

CsvWriter& CsvWriter::operator<<(const std::string& s) {
  sep();
  if (s.find_first_of(",\"\n") == std::string::npos) {
    file_.stream() << s;
  } else {
    file_.stream() << '"';
    for (char ch : s) file_.stream() << (ch == '"' ? "\"\"" : std::string(1, ch));
    file_.stream() << '"';
  }
  return *this;
}

void CsvWriter::end_row() {
  if (field_ != columns_)
    throw std::logic_error("CSV row has " + std::to_string(field_) + " fields, header has " + std::to_string(columns_));
  file_.stream() << '\n';
  field_ = 0;
}

void CsvWriter::commit() { file_.commit(); }

}  // namespace saunter
