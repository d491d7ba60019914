#include "saunter/util/output_lock.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "saunter/util/binary_codec.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter {
namespace fs = std::filesystem;
namespace {

// Locks this process holds, by lock file, with their descriptor and count: a second job on the same
// output in one process (a Python session keeping an earlier result, the study's nested jobs) is its
// own business, and flock() would refuse it, each open() being a description of its own.
struct Held {
  int fd = -1;
  int count = 0;
};
std::mutex g_mu;
std::map<std::string, Held> g_held;
std::set<std::string> g_swept;  // lock folders this process has cleaned of stale locks

constexpr int kHeldElsewhere = -1, kCannotOpen = -2;

// A forked child holds none of its parent's locks (its copies of the descriptors are closed, which
// leaves the parent's flocks alone): a child that takes a lock again is another process.
void fork_prepare() { g_mu.lock(); }
void fork_parent() { g_mu.unlock(); }
void fork_child() {
  for (const auto& [path, h] : g_held) ::close(h.fd);
  g_held.clear();
  g_swept.clear();
  g_mu.unlock();
}
[[maybe_unused]] const int g_atfork = ::pthread_atfork(fork_prepare, fork_parent, fork_child);

// Whether `fd` is still the file at `path` (a releasing run removes the file after its last
// holder's flock: a lock taken on a removed file is no lock).
bool same_file(int fd, const fs::path& path) {
  struct stat a {}, b {};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_ino == b.st_ino && a.st_dev == b.st_dev;
}

// The flock of `path` (created if `create`): its descriptor, kHeldElsewhere or kCannotOpen. A lock
// found taken is tried again `busy_tries` - 1 times, 5 ms apart: another run's sweep (below) holds
// a free lock file for a moment only, a running run holds it for good.
int acquire(const fs::path& path, bool create, int busy_tries) {
  int busy = 0;
  for (int attempt = 0; attempt < 64; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (create ? O_CREAT : 0), 0666);
    if (fd < 0) return kCannotOpen;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      if (++busy >= busy_tries) return kHeldElsewhere;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    if (same_file(fd, path)) return fd;
    ::close(fd);  // removed after we opened it: open the new one
    if (!create) return kCannotOpen;
  }
  return kCannotOpen;
}

void remove_and_close(const fs::path& path, int fd) {
  ::unlink(path.c_str());  // before the close: whoever opens it next sees the removal (same_file)
  ::close(fd);
}

// Removes the lock files of `dir` that no process holds (runs killed before they could), once per
// process and folder. Called with g_mu held.
void sweep(const fs::path& dir) {
  if (!g_swept.insert(dir.string()).second) return;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    if (p.extension() != ".lock" || g_held.count(p.string())) continue;
    const int fd = acquire(p, false, 1);
    if (fd >= 0) remove_and_close(p, fd);
  }
}

// `base`/saunter-locks if it is (or can be made) a folder this process can create files in; a new
// folder is made sticky and writable by all, as /tmp is, so that other users share it.
bool usable_lock_dir(const fs::path& base, fs::path& dir) {
  std::error_code ec;
  if (base.empty() || !fs::is_directory(base, ec)) return false;
  dir = base / "saunter-locks";
  if (fs::create_directory(dir, ec)) fs::permissions(dir, fs::perms::all | fs::perms::sticky_bit, ec);
  if (!fs::is_directory(dir, ec) || ::access(dir.c_str(), W_OK | X_OK) != 0) return false;
  dir = fs::canonical(dir, ec);
  return !ec;
}

}  // namespace

std::vector<fs::path> default_lock_bases() {
  std::vector<fs::path> bases;
  for (const char* env : {"XDG_RUNTIME_DIR", "TMPDIR"})
    if (const char* v = std::getenv(env); v && *v) bases.emplace_back(v);
  bases.emplace_back("/tmp");
  return bases;
}

OutputLock::OutputLock(const std::string& field, const fs::path& path) : OutputLock(field, path, default_lock_bases()) {}

OutputLock::OutputLock(const std::string& field, const fs::path& path, const std::vector<fs::path>& bases) {
  std::error_code ec;
  const fs::path key = fs::weakly_canonical(fs::absolute(path, ec), ec);
  std::vector<fs::path> files;
  for (const fs::path& base : bases) {
    fs::path dir;
    if (!usable_lock_dir(base, dir)) continue;
    const fs::path f = dir / (fnv1a64_hex(key.string()) + ".lock");
    if (std::find(files.begin(), files.end(), f) == files.end()) files.push_back(f);
  }
  if (files.empty()) {
    fs::create_directories(key.parent_path(), ec);  // the output's folder is made for the output anyway
    std::string name = ".";
    name += key.filename().string();
    name += ".saunter-lock";
    files.push_back(key.parent_path() / name);
  }
  const std::lock_guard<std::mutex> guard(g_mu);
  for (const fs::path& f : files) {
    if (f.extension() == ".lock") sweep(f.parent_path());
    Held& h = g_held[f.string()];
    if (h.count > 0) {
      ++h.count;
      held_.push_back(f);
      continue;
    }
    const int fd = acquire(f, true, 10);
    if (fd < 0) {
      g_held.erase(f.string());
      release();
      if (fd == kHeldElsewhere)
        throw OptionError(field, path.string(), "another saunter run is writing it now; wait for it to end or choose another name");
      throw OptionError(field, path.string(), "cannot make its lock file " + f.string() +
                                                  " (no usable lock folder under $XDG_RUNTIME_DIR, $TMPDIR or /tmp either)");
    }
    h = {fd, 1};
    held_.push_back(f);
  }
}

void OutputLock::release() {
  for (const fs::path& f : held_) {
    const auto it = g_held.find(f.string());
    if (it == g_held.end() || --it->second.count > 0) continue;
    remove_and_close(f, it->second.fd);
    g_held.erase(it);
  }
  held_.clear();
}

OutputLock::~OutputLock() {
  const std::lock_guard<std::mutex> guard(g_mu);
  release();
}

}  // namespace saunter
