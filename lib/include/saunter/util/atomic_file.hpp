#pragma once
/// Output files appear whole or not at all: write to a temporary beside the target, then rename.
#include <filesystem>
#include <fstream>

namespace saunter {

class AtomicFile {
 public:
  /// Opens a temporary file `<path>.tmp.<pid>` next to `path` (creating its folder), after removing
  /// such temporaries of processes that no longer run; throws IoError naming the path if it cannot
  /// be created.
  explicit AtomicFile(std::filesystem::path path);
  /// Removes the temporary unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  /// Flushes, closes and renames onto the target; throws IoError on an I/O failure (the target is
  /// then unchanged).
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `text` to `path` atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace saunter
