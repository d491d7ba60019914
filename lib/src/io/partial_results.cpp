#include "saunter/io/partial_results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "saunter/util/atomic_file.hpp"
#include "saunter/util/binary_codec.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter {

namespace fs = std::filesystem;

namespace {

std::string join_fields(const std::vector<std::string>& f) {
  std::string s;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (i) s += ',';
    s += f[i];
  }
  return s;
}

// Every line of a stream ends with a checksum field: FNV-1a 64 of the line before it, continuing
// from a hash of the run's parameters and the stream's name. A flipped digit, a line edited by hand
// or a stream copied from a run with other parameters then fails its check instead of resuming into
// a wrong result.
constexpr const char* kCheckColumn = "check";

std::uint64_t stream_seed(const nlohmann::json& parameters, const std::string& suffix) {
  const std::string key = parameters.dump() + '\0' + suffix;
  return fnv1a64(key.data(), key.size());
}

std::string checked_line(const std::vector<std::string>& f, std::uint64_t seed) {
  std::string s = join_fields(f);
  s += ',' + fnv1a64_hex(s, seed) + '\n';
  return s;
}

std::vector<std::string> with_check_column(std::vector<std::string> header) {
  header.emplace_back(kCheckColumn);
  return header;
}

// The complete lines of a file (a torn last line, without its newline, is left out).
std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::invalid_argument("checkpoint file " + p.string() + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<std::string> lines;
  std::size_t b = 0;
  for (std::size_t e; (e = text.find('\n', b)) != std::string::npos; b = e + 1) lines.push_back(text.substr(b, e - b));
  return lines;
}

std::string short_dump(const nlohmann::json& j) {
  std::string s = j.is_null() ? "none" : j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

}  // namespace

std::vector<std::string> split_partial_line(const std::string& line) { return split_commas(line); }

std::string format_partial_double(double v) {
  if (std::isnan(v)) return {};
  return format_exact(v);
}

double parse_partial_double(const std::string& s, const fs::path& file) {
  if (s.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size())
    throw std::invalid_argument("checkpoint file " + file.string() + ": '" + s + "' is not a number");
  return v;
}

long parse_partial_long(const std::string& s, const fs::path& file) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size())
    throw std::invalid_argument("checkpoint file " + file.string() + ": '" + s + "' is not an integer");
  return v;
}

FallReason parse_partial_fall_reason(const std::string& s, const fs::path& file) {
  if (const auto r = parse_fall_reason(s)) return *r;
  throw std::invalid_argument("checkpoint file " + file.string() + ": unknown fall reason '" + s + "'");
}

fs::path PartialResults::path(const fs::path& out, const std::string& suffix) {
  fs::path p = out;
  p += suffix.empty() ? std::string(".partial") : ".partial." + suffix;
  return p;
}

fs::path PartialResults::meta_path(const fs::path& out) { return path(out, "meta.json"); }

bool PartialResults::exists(const fs::path& out, const std::vector<PartialStream>& streams) {
  std::error_code ec;
  if (fs::exists(meta_path(out), ec)) return true;
  for (const auto& s : streams)
    if (fs::exists(path(out, s.suffix), ec)) return true;
  return false;
}

void PartialResults::remove(const fs::path& out, const std::vector<PartialStream>& streams) {
  std::error_code ec;
  for (const auto& s : streams) fs::remove(path(out, s.suffix), ec);
  fs::remove(meta_path(out), ec);
}

namespace {

// The path ("direct.follow.max_steps") of the first entry where `theirs` and `ours` differ, going
// down into objects on both sides so that a message can show the difference itself, not the start
// of a long object ("" if they are equal).
std::string first_difference(const nlohmann::json& theirs, const nlohmann::json& ours, const std::string& at) {
  if (theirs == ours) return "";
  if (!theirs.is_object() || !ours.is_object()) return at;
  const auto join = [&](const std::string& k) { return at.empty() ? k : at + "." + k; };
  for (const auto& [k, v] : ours.items()) {
    if (!theirs.contains(k)) return join(k);
    if (theirs[k] != v) return first_difference(theirs[k], v, join(k));
  }
  for (const auto& [k, v] : theirs.items())
    if (!ours.contains(k)) return join(k);
  return at;
}

// The entry at `path` ("a.b.c") of `j`; null if there is none.
nlohmann::json entry_at(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* e = &j;
  for (std::size_t from = 0; from <= path.size() && !path.empty();) {
    const std::size_t dot = std::min(path.find('.', from), path.size());
    const std::string k = path.substr(from, dot - from);
    if (!e->is_object() || !e->contains(k)) return nullptr;
    e = &(*e)[k];
    from = dot + 1;
  }
  return *e;
}

}  // namespace

void require_same_parameters(const fs::path& file, const nlohmann::json& theirs, const nlohmann::json& parameters,
                             const std::string& start_over) {
  if (theirs == parameters) return;
  std::string key = first_difference(theirs, parameters, "");
  if (key.empty()) key = "parameters";
  const nlohmann::json there = key == "parameters" ? theirs : entry_at(theirs, key);
  const nlohmann::json here = key == "parameters" ? parameters : entry_at(parameters, key);
  throw std::invalid_argument("checkpoint " + file.string() + " was made with different parameters (" + key + ": " +
                              short_dump(there) + " there, " + short_dump(here) +
                              " here); rerun with its arguments, or delete " + start_over + " to start over");
}

std::vector<PartialRows> PartialResults::load(const fs::path& out, const std::vector<PartialStream>& streams,
                                              const nlohmann::json& parameters) {
  const fs::path mp = meta_path(out);
  std::error_code ec;
  if (!fs::exists(mp, ec))
    throw std::invalid_argument("no checkpoint to resume: " + mp.string() +
                                " does not exist (the run finished, or was never started with this output)");
  nlohmann::json meta;
  try {
    std::ifstream in(mp);
    meta = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    // A damaged file is not an unknown one: say where its JSON breaks (the byte of the error).
    throw std::invalid_argument("checkpoint file " + mp.string() + ": not valid JSON (at byte " +
                                std::to_string(e.byte) + "); delete " + path(out).string() + "* to start over");
  }
  if (!meta.is_object() || !meta.contains("parameters"))
    throw std::invalid_argument("checkpoint file " + mp.string() + ": not a checkpoint description (no parameters)");
  const nlohmann::json& theirs = meta["parameters"];
  require_same_parameters(mp, theirs, parameters, path(out).string() + "*");
  std::vector<PartialRows> rows;
  for (const auto& s : streams) {
    const fs::path p = path(out, s.suffix);
    const std::vector<std::string> lines = read_lines(p);
    const std::uint64_t seed = stream_seed(parameters, s.suffix);
    if (lines.empty() || lines[0] + '\n' != checked_line(with_check_column(s.header), seed))
      throw std::invalid_argument("checkpoint file " + p.string() +
                                  ": unexpected header or made by another run; delete " + path(out).string() +
                                  "* to start over");
    PartialRows r;
    for (std::size_t l = 1; l < lines.size(); ++l) {
      std::vector<std::string> f = split_partial_line(lines[l]);
      const bool ok = f.size() == s.header.size() + 1 && checked_line({f.begin(), f.end() - 1}, seed) == lines[l] + '\n';
      if (!ok)
        throw std::invalid_argument("checkpoint file " + p.string() + " line " + std::to_string(l + 1) +
                                    " is corrupt (checksum mismatch); delete " + path(out).string() +
                                    "* to start over");
      f.pop_back();
      r.push_back(std::move(f));
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

PartialResults::PartialResults(const fs::path& out, std::vector<PartialStream> streams, const nlohmann::json& meta,
                               const std::vector<PartialRows>& initial)
    : out_(out), streams_(std::move(streams)) {
  if (!meta.is_object() || !meta.contains("parameters"))
    throw std::logic_error("PartialResults: meta must hold the run's parameters");
  // The streams first and the meta.json last, so that a new checkpoint whose writing fails (a full
  // disk) leaves no meta.json naming streams that are not there: what it wrote is removed again.
  // A resumed one (its meta.json already there) keeps its earlier files, each replaced whole or not
  // at all. Callers pass empty `initial` streams for a fresh run too, so the meta.json decides.
  std::error_code ec;
  const bool fresh = !fs::exists(meta_path(out_), ec);
  try {
    for (std::size_t i = 0; i < streams_.size(); ++i) {
      seeds_.push_back(stream_seed(meta["parameters"], streams_[i].suffix));
      std::string text = checked_line(with_check_column(streams_[i].header), seeds_[i]);
      if (i < initial.size())
        for (const auto& r : initial[i]) text += checked_line(r, seeds_[i]);
      const fs::path p = path(out_, streams_[i].suffix);
      write_file_atomically(p, text);
      auto f = std::make_unique<std::ofstream>(p, std::ios::out | std::ios::app | std::ios::binary);
      if (!*f) throw IoError(p, "cannot be opened for appending");
      files_.push_back(std::move(f));
    }
    write_file_atomically(meta_path(out_), meta.dump(2) + "\n");
  } catch (...) {
    close();
    if (fresh) remove(out_, streams_);
    throw;
  }
}

PartialResults::~PartialResults() { close(); }

void PartialResults::append(std::size_t i, const PartialRows& rows) {
  std::string text;
  for (const auto& r : rows) text += checked_line(r, seeds_.at(i));
  std::lock_guard<std::mutex> lock(mu_);
  std::ofstream& f = *files_.at(i);
  f << text << std::flush;
  if (!f) throw IoError(path(out_, streams_[i].suffix), "write failed (disk full?)");
}

void PartialResults::close() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& f : files_)
    if (f && f->is_open()) f->close();
}

}  // namespace saunter
