#include "saunter/util/output_set.hpp"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/util/binary_codec.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter {

namespace fs = std::filesystem;

namespace {

thread_local OutputSet* t_current = nullptr;

bool is_meta(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.size() > 10 && n.compare(n.size() - 10, 10, ".meta.json") == 0;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p, "cannot be read back");
  return {std::istreambuf_iterator<char>(in), {}};
}

// fnv1a64_hex of a file's bytes, read in blocks (a basin's cell CSV is 11 MB: read whole through
// istreambuf_iterator it cost a third of the write).
std::string file_checksum(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p, "cannot be read back");
  std::vector<char> buf(1 << 20);
  std::uint64_t h = kFnv1a64Offset;
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = fnv1a64(buf.data(), static_cast<std::size_t>(in.gcount()), h);
  }
  if (in.bad()) throw IoError(p, "cannot be read back");
  return fnv1a64_hex({}, h);  // no more bytes: formats h
}

// Adds the set's record to the staged meta.json `tmp` of `target`: every file of the set in the
// meta.json's folder, by name, with the checksum of the bytes about to be renamed into place.
// `sums`: the checksums of the data files read so far (each is read once, however many meta.json
// files beside it list it: a basin's 11 MB cell CSV was read and hashed twice).
void record_set(const fs::path& target, const fs::path& tmp, const std::vector<std::pair<fs::path, fs::path>>& staged,
                std::map<fs::path, std::string>& sums) {
  nlohmann::json meta = nlohmann::json::parse(read_all(tmp), nullptr, false);
  if (!meta.is_object()) return;  // not a meta.json of ours: left as written
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [t, f] : staged)
    if (!is_meta(t) && t.parent_path() == target.parent_path()) {
      auto it = sums.find(f);
      if (it == sums.end()) it = sums.emplace(f, file_checksum(f)).first;
      files[t.filename().string()] = it->second;
    }
  meta["output_set"] = {{"files", files}};
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  out << meta.dump(2) << "\n";
  out.flush();
  if (!out) throw IoError(target, "write failed (disk full?)");
}

}  // namespace

OutputSet::OutputSet() : outer_(t_current) {
  if (!outer_) t_current = this;
}

OutputSet::~OutputSet() {
  if (outer_) return;
  t_current = nullptr;
  if (committed_) return;
  std::error_code ec;
  for (const auto& [target, tmp] : staged_) fs::remove(tmp, ec);
}

OutputSet* OutputSet::current() { return t_current; }

void OutputSet::after_commit(std::function<void()> action) {
  if (t_current) t_current->after_.push_back(std::move(action));
  else action();
}

void OutputSet::stage(const fs::path& target, const fs::path& tmp) {
  const auto same = [&](const auto& e) { return e.first == target; };
  staged_.erase(std::remove_if(staged_.begin(), staged_.end(), same), staged_.end());
  staged_.emplace_back(target, tmp);
}

void OutputSet::commit() {
  if (outer_) return;  // the outer set renames
  std::map<fs::path, std::string> sums;
  for (const auto& [target, tmp] : staged_)
    if (is_meta(target)) record_set(target, tmp, staged_, sums);
  // Data files first, each meta.json last: a crash between renames leaves a meta.json whose
  // record does not match the data beside it, which check_output_set reports.
  std::stable_partition(staged_.begin(), staged_.end(), [](const auto& e) { return !is_meta(e.first); });
  for (auto it = staged_.begin(); it != staged_.end(); ++it) {
    if (auto why = not_replaceable(it->first)) throw IoError(it->first, *why);
    std::error_code ec;
    fs::rename(it->second, it->first, ec);
    if (ec) throw IoError(it->first, "cannot replace it with " + it->second.filename().string() + ": " + ec.message());
  }
  committed_ = true;
  for (const auto& a : after_) a();
}

std::string check_output_set(const fs::path& meta) {
  std::error_code ec;
  if (!fs::is_regular_file(meta, ec)) return meta.filename().string() + " is missing";
  const nlohmann::json j = nlohmann::json::parse(read_all(meta), nullptr, false);
  if (!j.is_object() || !j.contains("output_set")) return "";
  const auto& files = j["output_set"].value("files", nlohmann::json::object());
  for (const auto& [name, sum] : files.items()) {
    const fs::path f = meta.parent_path() / name;
    if (!fs::is_regular_file(f, ec)) return name + " is missing";
    if (!sum.is_string() || fnv1a64_hex(read_all(f)) != sum.get<std::string>())
      return name + " was changed or belongs to another run than " + meta.filename().string();
  }
  return "";
}

}  // namespace saunter
