#pragma once
/// One run per output at a time: two runs writing the same file would interleave their checkpoints
/// or silently lose one result. The lock is an flock(2) on a file in the temporary folder named
/// after the output's absolute path, so nothing is created beside the output, and the kernel
/// releases it when the process ends however it ends (no stale locks after kill -9).
#include <filesystem>
#include <string>

namespace saunter {

class OutputLock {
 public:
  /// Locks `path` for this process; throws OptionError(field, path, ...) if another process holds
  /// its lock. A failure to create the lock file (no temporary folder) is not an error: the run
  /// goes on unlocked.
  OutputLock(const std::string& field, const std::filesystem::path& path);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
  std::filesystem::path lock_path_;
};

}  // namespace saunter
