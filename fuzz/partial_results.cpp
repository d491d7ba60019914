// Partial-result checkpoints (bifurcation, basin and basin-sweep --resume). The input is a bundle
// of the files of one checkpoint:
//   line 1   orbit | basin | basin-sweep
//   line 2   the meta.json (one line; its "parameters" are the run's and say the grid)
//   then     "--- <suffix>" (nothing for out.partial itself) and that stream's lines, per stream.
// The streams are written with PartialResults, which checksums every line afresh, so mutations
// reach the job's own row parsers; the bundle's lines are kept as they are but for their checksum
// field. Corpus seeds are bundles of real checkpoints (scripts/fuzz.sh seeds).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "saunter/analysis/basin_output.hpp"
#include "saunter/analysis/basin_sweep.hpp"
#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/io/partial_results.hpp"

namespace {

namespace fs = std::filesystem;
using namespace saunter;
using nlohmann::json;

StateVector vec(const json& j) {
  const auto v = j.get<std::vector<double>>();
  return Eigen::Map<const StateVector>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// The grid a run's parameters describe (BasinGrid::to_json's layout).
analysis::BasinGrid grid_of(const json& g) {
  analysis::BasinGrid grid;
  grid.base = vec(g.at("base"));
  for (const json& a : g.at("axes")) {
    analysis::BasinAxis x;
    if (a.contains("direction"))
      x.direction = vec(a.at("direction"));
    else
      x.coordinate = a.at("coordinate").get<int>();
    x.lo = a.at("lo").get<double>();
    x.hi = a.at("hi").get<double>();
    x.cells = a.at("cells").get<long>();
    grid.axes.push_back(x);
  }
  return grid;
}

// The loader of `kind` with the options the parameters describe, or nothing if they describe none
// (a mutation of the harness's own input, not of what the loader parses).
std::function<void()> loader(const std::string& kind, const fs::path& out, const WalkerModel& model, const json& p) {
  try {
    if (kind == "orbit") {
      analysis::OrbitDiagramOptions opt;
      opt.slope_min = p.at("slope_min").get<double>();
      opt.slope_max = p.at("slope_max").get<double>();
      opt.slope_count = p.at("slope_count").get<long>();
      opt.record = p.at("record").get<long>();
      opt.start = vec(p.at("start"));
      opt.validate(model);
      return [=, &model] { (void)analysis::OrbitCheckpoint::load(out, model, opt, p); };
    }
    if (kind == "basin") {
      const analysis::BasinGrid grid = grid_of(p.at("grid"));
      grid.validate(model);
      return [=, &model] { (void)analysis::BasinCheckpoint::load(out, model, grid, p); };
    }
    if (kind == "basin-sweep") {
      analysis::BasinSweepOptions opt;
      opt.grid = grid_of(p.at("grid"));
      opt.slope_min = p.at("slope_min").get<double>();
      opt.slope_max = p.at("slope_max").get<double>();
      opt.slope_count = p.at("slope_count").get<long>();
      opt.validate(model);
      return [=, &model] { (void)analysis::BasinSweepCheckpoint::load(out, model, opt, p); };
    }
  } catch (const json::exception&) {
  } catch (const std::invalid_argument&) {
  }
  return {};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  std::string kind, meta_line, line;
  if (!std::getline(in, kind) || !std::getline(in, meta_line)) return 0;
  json meta = json::parse(meta_line, nullptr, false);
  if (!meta.is_object() || !meta.contains("parameters") || !meta["parameters"].is_object()) return 0;
  std::vector<PartialStream> streams;
  std::vector<PartialRows> rows;
  bool header_next = false;
  while (std::getline(in, line)) {
    if (line.rfind("---", 0) == 0) {
      std::string suffix = line.size() > 4 ? line.substr(4) : std::string();
      // Stream names are ours (a few letters), never paths: keep the fuzzer's files in their folder.
      if (suffix.size() > 16 || suffix.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") != std::string::npos ||
          streams.size() >= 4)
        return 0;
      streams.push_back({suffix, {}});
      rows.emplace_back();
      header_next = true;
      continue;
    }
    if (streams.empty()) return 0;
    std::vector<std::string> f = split_partial_line(line);
    if (!f.empty()) f.pop_back();  // the checksum, recomputed on writing
    for (const auto& x : f)
      if (x.find_first_of(",\n\"") != std::string::npos) return 0;  // not a field PartialResults writes
    if (header_next) {
      if (!f.empty() && f.back() == "check") f.pop_back();  // PartialResults adds the column again
      streams.back().header = f;
    }
    else
      rows.back().push_back(f);
    header_next = false;
  }
  if (streams.empty()) return 0;
  static const ModelPtr model = make_model("arc-foot");
  static const fs::path out = fuzz::write_input("o.csv", nullptr, 0);
  try {
    PartialResults files(out, streams, meta, rows);
    files.close();
  } catch (const std::invalid_argument&) {
    return 0;  // a stream name or header that is not a file name / not writable: not a checkpoint
  }
  if (const auto f = loader(kind, out, *model, meta["parameters"])) fuzz::expect_refusal_or_success(f);
  return 0;
}
