#include "test_support.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace saunter::test {

std::filesystem::path source_dir() { return SAUNTER_SOURCE_DIR; }
std::filesystem::path shared_reference_dir() { return source_dir().parent_path() / "shared" / "reference"; }

static std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CsvTable read_csv(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot open " + p.string());
  CsvTable t;
  std::string line;
  std::getline(in, line);
  t.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(split(line));
  return t;
}

const std::string& CsvTable::text(std::size_t row, const std::string& col) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == col) return rows.at(row).at(i);
  throw std::runtime_error("no column " + col);
}

double CsvTable::num(std::size_t row, const std::string& col) const {
  const std::string& t = text(row, col);
  return t.empty() ? std::nan("") : std::stod(t);
}

StateVector vec(std::initializer_list<double> v) {
  StateVector s(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) s[i++] = x;
  return s;
}

const StateVector kGarcia009 = vec({0.20031090049483, -0.19983247291764});
const StateVector kArcGait = vec({0.39946283421933887, -1.6331256938020737, 1.7518529674884624});

TempDir::TempDir(const std::string& prefix) {
  path_ = std::filesystem::temp_directory_path() /
          (prefix + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace saunter::test
