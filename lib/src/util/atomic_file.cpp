#include "saunter/util/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "saunter/util/io_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/output_set.hpp"

namespace saunter {

namespace {

// A temporary "<name>.tmp.<pid>" beside `target` whose process is gone was left by a run killed
// between writing and renaming (kill -9, a power cut): remove it. A live process's temporary is
// left alone (two runs on one output are kept apart by the output lock, not here).
void remove_stale_temporaries(const std::filesystem::path& target) {
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code rm;
      std::filesystem::remove(it->path(), rm);
    }
  }
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  tmp_ = path_;
  tmp_ += ".tmp." + std::to_string(::getpid());
  std::error_code ec;
  if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path(), ec);
  remove_stale_temporaries(path_);
  out_.open(tmp_, std::ios::out | std::ios::trunc);
  if (!out_) throw IoError(path_, std::string("cannot be created: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw IoError(path_, "write failed (disk full?)");
  // Checked again at the rename, for the files no option names (meta.json beside an output) and
  // for a node that appeared since the run's checks.
  if (auto why = not_replaceable(path_)) throw IoError(path_, *why);
  if (OutputSet* set = OutputSet::current()) {  // renamed with the rest of the run's files
    set->stage(path_, tmp_);
    committed_ = true;
    return;
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw IoError(path_, "cannot replace it with " + tmp_.filename().string() + ": " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  AtomicFile f(path);
  f.stream() << text;
  f.commit();
}

}  // namespace saunter
