#include "saunter/util/output_path.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "saunter/util/option_error.hpp"

namespace saunter {

namespace fs = std::filesystem;

std::optional<std::string> not_replaceable(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (ec || !fs::exists(st) || fs::is_regular_file(st)) return std::nullopt;
  // The rename that commits an output would put a regular file where a device node, a FIFO or a
  // link was (as root, over /dev/null): refused instead, whatever the permissions say.
  const auto kind = [&]() -> std::string {
    switch (st.type()) {
      case fs::file_type::symlink: return "a symbolic link";
      case fs::file_type::character: return "a character device";
      case fs::file_type::block: return "a block device";
      case fs::file_type::fifo: return "a FIFO";
      case fs::file_type::socket: return "a socket";
      case fs::file_type::directory: return "a directory";
      default: return "not a regular file";
    }
  }();
  return "is " + kind + "; an output may only replace a regular file (name a new or regular file)";
}

void check_output_path(const std::string& field, const fs::path& path) {
  if (path.empty()) throw OptionError(field, "", "must name a file");
  const std::string p = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw OptionError(field, p, "is a directory");
  if (auto why = not_replaceable(path)) throw OptionError(field, p, *why);
  // The folder is created when the file is written: the nearest existing ancestor must be a
  // writable directory (and nothing on the way may be a file).
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  fs::path existing = dir;
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing.parent_path() != existing)
    existing = existing.parent_path();
  if (!fs::exists(existing, ec)) existing = ".";
  if (!fs::is_directory(existing, ec))
    throw OptionError(field, p, existing.string() + " is not a directory, so " + dir.string() + " cannot be created");
  if (::access(existing.c_str(), W_OK | X_OK) != 0)
    throw OptionError(field, p, "directory " + existing.string() + " is not writable");
  using fs::perms;
  // A folder without any write permission bit is read-only for everyone, root included (whom
  // access() lets write), as read-only files are below.
  const fs::file_status dst = fs::status(existing, ec);
  if (!ec && (dst.permissions() & (perms::owner_write | perms::group_write | perms::others_write)) == perms::none)
    throw OptionError(field, p, "directory " + existing.string() + " is read-only");
  // Some folders pass every permission check and still refuse new files (/proc, a read-only
  // mount): try, with a name no output has, and remove it at once.
  const fs::path probe = existing / (".saunter-probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    if (errno != EEXIST)
      throw OptionError(field, p, "no file can be created in " + existing.string() + ": " + std::strerror(errno));
  } else {
    ::close(fd);
    ::unlink(probe.c_str());
  }
  if (fs::exists(path, ec) && ::access(path.c_str(), W_OK) != 0) throw OptionError(field, p, "the file is not writable");
  // A read-only file is a request not to replace it, also for root (whom access() lets write) and
  // although the atomic rename could replace it: refused in every command alike.
  const fs::file_status st = fs::status(path, ec);
  if (!ec && fs::is_regular_file(st) &&
      (st.permissions() & (perms::owner_write | perms::group_write | perms::others_write)) == perms::none)
    throw OptionError(field, p, "the file is read-only; make it writable or choose another name");
}

void check_output_directory(const std::string& field, const fs::path& dir) {
  if (dir.empty()) throw OptionError(field, "", "must name a directory");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw OptionError(field, dir.string(), "is a file, not a directory");
  // Its files must be creatable: the same checks as for a file inside it.
  try {
    check_output_path(field, dir / ".saunter-output");
  } catch (const OptionError& e) {
    throw OptionError(field, dir.string(), e.reason());
  }
}

void check_distinct_outputs(const std::string& field_a, const fs::path& a, const std::string& field_b, const fs::path& b) {
  if (a.lexically_normal() == b.lexically_normal())
    throw OptionError(field_b, b.string(), "must differ from {" + field_a + "}");
}

fs::path sibling_path(const fs::path& path, const std::string& suffix) {
  fs::path s = path.parent_path() / path.stem();
  s += suffix;
  return s;
}

}  // namespace saunter
