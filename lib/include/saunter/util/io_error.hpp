#pragma once
/// A file that could not be read or written although the request was valid (disk full, a folder
/// removed during the run, permissions changed): names the file and the cause. Front ends report it
/// as a failure of the run (exit 1), not as bad input and not as an internal error.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace saunter {

class IoError : public std::runtime_error {
 public:
  IoError(std::filesystem::path path, const std::string& what)
      : std::runtime_error(path.string() + ": " + what), path_(std::move(path)) {}
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace saunter
