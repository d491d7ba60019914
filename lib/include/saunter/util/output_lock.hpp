#pragma once
/// One run per output at a time: two runs writing the same file would interleave their checkpoints
/// or silently lose one result. The lock is an flock(2) on a file named after the output's absolute
/// path, taken in every usable lock folder (`saunter-locks/` under $XDG_RUNTIME_DIR, under $TMPDIR
/// and under /tmp), so that two runs with different environments still meet in one of them; where
/// none can be used, beside the output (`.<name>.saunter-lock`). The kernel releases a lock when the
/// process ends however it ends; the lock file is removed when the lock is released, and a lock file
/// nobody holds (left by a killed run) is removed by the next run that looks in its folder.
#include <filesystem>
#include <string>
#include <vector>

namespace saunter {

class OutputLock {
 public:
  /// Locks `path` for this process; throws OptionError(field, path, ...) if another process holds
  /// its lock, or if no lock file can be made anywhere (never an unlocked run).
  OutputLock(const std::string& field, const std::filesystem::path& path);
  /// The same with the folders under which saunter-locks/ is tried given (tests; the default is
  /// default_lock_bases()); with none usable, the lock is beside the output.
  OutputLock(const std::string& field, const std::filesystem::path& path,
             const std::vector<std::filesystem::path>& bases);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  /// The lock files this lock holds.
  const std::vector<std::filesystem::path>& files() const { return held_; }

 private:
  void release();
  std::vector<std::filesystem::path> held_;
};

/// $XDG_RUNTIME_DIR, $TMPDIR (each if set) and /tmp.
std::vector<std::filesystem::path> default_lock_bases();

}  // namespace saunter
