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
/// The file's bytes (empty if it cannot be read).
std::string file_text(const std::filesystem::path& p);

StateVector vec(std::initializer_list<double> v);

/// Garcia's stable simplest-walker gait at slope 0.009, and the arc-foot walker's passive gait at
/// 0.078 (docs/model.md): the centres of the small basin and orbit runs.
extern const StateVector kGarcia009;
extern const StateVector kArcGait;

/// A fresh directory under the system's temporary directory, named after the running test and
/// removed with everything in it at the end of the scope.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace saunter::test
