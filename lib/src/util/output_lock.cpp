#include "saunter/util/output_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

#include "saunter/util/binary_codec.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter {
namespace {

// FNV-1a: the same name for the same path in every build (std::hash promises no such thing).

// Locks this process holds, by lock file, with their descriptor and count: a second job on the same
// output in one process (a Python session keeping an earlier result) is its own business, and
// flock() would refuse it, each open() being a description of its own.
struct Held {
  int fd = -1;
  int count = 0;
};
std::mutex g_mu;
std::map<std::string, Held> g_held;

}  // namespace

OutputLock::OutputLock(const std::string& field, const std::filesystem::path& path) {
  std::error_code ec;
  const std::string key = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec).string();
  std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
  if (ec) return;
  dir /= "saunter-locks";
  std::filesystem::create_directories(dir, ec);
  lock_path_ = dir / (fnv1a64_hex(key) + ".lock");
  const std::lock_guard<std::mutex> guard(g_mu);
  Held& h = g_held[lock_path_.string()];
  if (h.count > 0) {
    ++h.count;
    fd_ = h.fd;
    return;
  }
  const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) {
    g_held.erase(lock_path_.string());
    return;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    g_held.erase(lock_path_.string());
    throw OptionError(field, path.string(), "another saunter run is writing it now; wait for it to end or choose another name");
  }
  h = {fd, 1};
  fd_ = fd;
}

OutputLock::~OutputLock() {
  // The lock file stays (removing it would race with a run that has just opened it); it is empty.
  if (fd_ < 0) return;
  const std::lock_guard<std::mutex> guard(g_mu);
  const auto it = g_held.find(lock_path_.string());
  if (it != g_held.end() && --it->second.count == 0) {
    ::close(it->second.fd);
    g_held.erase(it);
  }
}

}  // namespace saunter
