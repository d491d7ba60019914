#include "saunter/analysis/comparison_checkpoint.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "saunter/io/partial_results.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/binary_codec.hpp"

#include "detail/item_codec.hpp"

namespace saunter::analysis {
namespace fs = std::filesystem;

namespace {
constexpr const char* kMagic = "SNTRCMPR";
constexpr std::uint32_t kVersion = 1;
}  // namespace

fs::path ComparisonCheckpoint::path(const fs::path& out) { return fs::path(out.string() + ".partial"); }

bool ComparisonCheckpoint::exists(const fs::path& out) {
  std::error_code ec;
  return fs::exists(path(out), ec);
}

void ComparisonCheckpoint::remove(const fs::path& out) {
  std::error_code ec;
  fs::remove(path(out), ec);
}

std::vector<SlopeComparison> ComparisonCheckpoint::load(const fs::path& out, const ComparisonOptions& opt,
                                                        const nlohmann::json& parameters) {
  const fs::path file = path(out);
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw std::invalid_argument("no checkpoint to resume: " + file.string() +
                                " does not exist (the run finished, or was never started with this output)");
  if (!fs::is_regular_file(file, ec)) throw std::invalid_argument("checkpoint " + file.string() + " is not a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::invalid_argument("checkpoint " + file.string() + " cannot be read");
  std::vector<SlopeComparison> slopes;
  try {
    read_binary_header(in, kMagic, kVersion, "a saunter compare checkpoint");
    SectionReader m(in, "CMPM");
    const nlohmann::json meta = nlohmann::json::parse(m.string(), nullptr, false);
    m.finish();
    if (meta.is_discarded() || !meta.is_object() || !meta.contains("parameters"))
      m.corrupt("not a checkpoint description (no parameters)");
    require_same_parameters(file, meta["parameters"], parameters, file.string());
    SectionReader nr(in, "CMPN");
    const auto count = nr.pod<std::uint64_t>();
    nr.finish();
    if (count > static_cast<std::uint64_t>(opt.slopes))
      throw std::invalid_argument("holds " + std::to_string(count) + " slopes, the grid has " + std::to_string(opt.slopes));
    std::set<int> seen;
    for (std::uint64_t i = 0; i < count; ++i) {
      SectionReader s(in, "CMPS");
      SlopeComparison c = detail::get_slope_comparison(s);
      s.finish();
      if (c.index < 0 || c.index >= opt.slopes || !seen.insert(c.index).second)
        s.corrupt("slope " + std::to_string(c.index) + " is not on the grid or is there twice");
      if (c.rows.size() != opt.controllers.size())
        s.corrupt(std::to_string(c.rows.size()) + " rows for " + std::to_string(opt.controllers.size()) + " controllers");
      for (std::size_t j = 0; j < c.rows.size(); ++j)
        if (c.rows[j].controller != opt.controllers[j]) s.corrupt("a row of another controller");
      slopes.push_back(std::move(c));
    }
    if (in.peek() != std::char_traits<char>::eof()) throw std::invalid_argument("bytes after the last slope");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    // require_same_parameters names the file itself.
    if (what.rfind("checkpoint ", 0) == 0) throw;
    throw std::invalid_argument("checkpoint " + file.string() + ": " + what);
  }
  return slopes;
}

ComparisonCheckpoint::ComparisonCheckpoint(fs::path out, nlohmann::json meta, std::vector<SlopeComparison> finished)
    : out_(std::move(out)), meta_(std::move(meta)), slopes_(std::move(finished)) {
  if (!meta_.contains("parameters")) throw std::logic_error("ComparisonCheckpoint: meta without parameters");
}

void ComparisonCheckpoint::append(const SlopeComparison& s) {
  const std::lock_guard<std::mutex> lock(mu_);
  slopes_.push_back(s);
  write_locked();
}

void ComparisonCheckpoint::write() {
  const std::lock_guard<std::mutex> lock(mu_);
  write_locked();
}

void ComparisonCheckpoint::write_locked() const {
  std::ostringstream os(std::ios::binary);
  write_binary_header(os, kMagic, kVersion);
  SectionWriter m("CMPM");
  m.string(meta_.dump());
  m.write_to(os);
  SectionWriter n("CMPN");
  n.pod(static_cast<std::uint64_t>(slopes_.size()));
  n.write_to(os);
  for (const SlopeComparison& c : slopes_) {
    SectionWriter s("CMPS");
    detail::put(s, c);
    s.write_to(os);
  }
  write_file_atomically(path(out_), std::move(os).str());
}

}  // namespace saunter::analysis
