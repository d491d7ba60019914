#pragma once
// Paths and small helpers shared by the tests.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "saunter/model/state_vector.hpp"

namespace saunter::test {

std::filesystem::path source_dir();
/// ../shared/reference beside the project root, if present.
std::filesystem::path shared_reference_dir();

/// A numeric CSV with a header; non-numeric fields are kept as text.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  double num(std::size_t row, const std::string& col) const;
  const std::string& text(std::size_t row, const std::string& col) const;
};
CsvTable read_csv(const std::filesystem::path& p);

StateVector vec(std::initializer_list<double> v);

}  // namespace saunter::test
