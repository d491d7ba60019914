#include "golden/golden_files.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace saunter::test {
namespace fs = std::filesystem;
namespace {

std::string slurp_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from.empty()) return s;
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
  return s;
}

// Wall-clock figures differ from run to run; paths differ from machine to machine.
const std::set<std::string> kTimingKeys{"wall_time", "elapsed_seconds", "seconds", "time_to_threshold"};

void normalise_json(nlohmann::json& j, const std::string& dir) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (kTimingKeys.count(it.key()) && it.value().is_number()) it.value() = 0;
      else if (it.key() == "lanes" && it.value().is_number()) it.value() = 0;  // the default follows the CPU's SIMD width
      else if ((it.key() == "build" || it.key() == "simd") && it.value().is_string()) it.value() = "";  // compiler, flags, CPU
      else if (it.key() == "checksum" && it.value().is_string()) it.value() = "";  // covers the wall times
      else if (it.key() == "output_set" && it.value().is_object() && it.value().contains("files")) {
        for (auto& sum : it.value()["files"]) sum = "";  // checksums of bytes that differ in the last digit by compiler
      }
      else if (it.key() == "curve" && it.value().is_array()) {
        for (auto& row : it.value())
          if (row.is_array() && !row.empty()) row[0] = 0;  // learning-study run records: wall time first
      } else normalise_json(it.value(), dir);
    }
  } else if (j.is_array()) {
    for (auto& e : j) normalise_json(e, dir);
  } else if (j.is_string()) {
    std::string s = replace_all(j.get<std::string>(), "'" SAUNTER_EXE "'", "saunter");
    s = replace_all(s, SAUNTER_EXE, "saunter");
    s = replace_all(s, dir + "/", "");
    s = replace_all(s, source_dir().string(), "$SRC");
    j = s;
  }
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

std::string normalise_csv(const std::string& text) {
  std::stringstream in(text);
  std::string line, out;
  std::vector<bool> drop;
  bool header = true;
  while (std::getline(in, line)) {
    const auto f = split(line);
    if (header) {
      for (const auto& h : f) drop.push_back(kTimingKeys.count(h) > 0);
      header = false;
    }
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (i) out += ',';
      out += i < drop.size() && drop[i] ? "0" : f[i];
    }
    out += '\n';
  }
  return out;
}

}  // namespace

std::vector<GoldenCase> golden_cases() {
  std::ifstream in(source_dir() / "tests/golden/cases.txt");
  std::vector<GoldenCase> cases;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    cases.push_back({line.substr(0, tab), line.substr(tab + 1)});
  }
  return cases;
}

GoldenCase golden_case(const std::string& name) {
  for (const auto& c : golden_cases())
    if (c.name == name) return c;
  throw std::runtime_error("no golden case " + name);
}

fs::path golden_dir(const std::string& name) { return source_dir() / "tests/golden" / name; }

std::string normalised_output(const fs::path& p, const fs::path& run_dir) {
  const std::string raw = slurp_file(p);
  const std::string dir = fs::weakly_canonical(run_dir).string();
  if (p.extension() == ".json" || p.filename() == "stdout.txt") {
    auto j = nlohmann::json::parse(raw, nullptr, false);
    if (j.is_discarded()) return raw;
    normalise_json(j, dir);
    return j.dump(1) + "\n";
  }
  if (p.extension() == ".csv") return normalise_csv(raw);
  return raw;
}

std::vector<fs::path> output_files(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() != ".ckpt") files.push_back(fs::relative(e.path(), dir));
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace saunter::test
