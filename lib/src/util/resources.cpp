#include "saunter/util/resources.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "saunter/util/option_error.hpp"

namespace saunter {
namespace {

std::uint64_t limit_from_env(const char* name, std::uint64_t fallback) {
  if (const char* v = std::getenv(name)) {
    char* end = nullptr;
    const unsigned long long x = std::strtoull(v, &end, 10);
    if (end != v && *end == '\0') return x;
  }
  return fallback;
}

}  // namespace

std::uint64_t available_memory() {
  std::uint64_t bytes = 0;
  std::ifstream in("/proc/meminfo");
  for (std::string key; in >> key;) {
    std::uint64_t kb = 0;
    std::string unit;
    in >> kb >> unit;
    if (key == "MemAvailable:") {
      bytes = kb * 1024;
      break;
    }
  }
  if (bytes == 0) {
    const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && size > 0) bytes = static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(size);
  }
  return limit_from_env("SAUNTER_MEMORY_LIMIT", bytes);
}

std::uint64_t free_disk(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path p = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  while (!std::filesystem::exists(p, ec) && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
  struct statvfs s {};
  std::uint64_t bytes = UINT64_MAX;
  if (::statvfs(p.c_str(), &s) == 0) bytes = static_cast<std::uint64_t>(s.f_bavail) * s.f_frsize;
  return limit_from_env("SAUNTER_DISK_LIMIT", bytes);
}

std::string format_bytes(double b) {
  char buf[32];
  if (b >= 1e12) std::snprintf(buf, sizeof buf, "%.1f TB", b / 1e12);
  else if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  else if (b >= 1e6) std::snprintf(buf, sizeof buf, "%.0f MB", b / 1e6);
  else if (b >= 1e3) std::snprintf(buf, sizeof buf, "%.0f kB", b / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f bytes", b);
  return buf;
}

void require_memory(const std::string& field, const std::string& value, double bytes, const std::string& what) {
  const double have = static_cast<double>(available_memory());
  if (bytes > 0.8 * have)
    throw OptionError(field, value,
                      what + " would take about " + format_bytes(bytes) + " of memory; " + format_bytes(have) +
                          " is available");
}

void require_disk(const std::string& field, const std::string& value, const std::filesystem::path& path, double bytes,
                  const std::string& what) {
  const double have = static_cast<double>(free_disk(path));
  if (bytes > have)
    throw OptionError(field, value,
                      what + " would take about " + format_bytes(bytes) + " on disk; " + format_bytes(have) +
                          " is free there");
}

}  // namespace saunter
