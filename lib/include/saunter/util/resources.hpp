#pragma once
/// What a request needs against what the machine has: memory and disk estimated before any work
/// starts, so that an impossible request is refused at once with how much it would take (instead
/// of std::bad_alloc after an hour, or a disk filled to the last byte).
#include <cstdint>
#include <filesystem>
#include <string>

namespace saunter {

/// Memory a new allocation can use now [bytes]: MemAvailable of /proc/meminfo (physical memory if
/// that is not readable). SAUNTER_MEMORY_LIMIT (bytes) overrides it, for tests.
std::uint64_t available_memory();
/// Free space for a file at `path` [bytes] (of its nearest existing ancestor's file system).
/// SAUNTER_DISK_LIMIT (bytes) overrides it, for tests.
std::uint64_t free_disk(const std::filesystem::path& path);
/// "1.2 GB", "340 MB", "12 kB", "80 bytes".
std::string format_bytes(double bytes);

/// Throws OptionError(field, value, "... needs about X of memory; Y is available") if `bytes`
/// (what `what` holds) exceeds 80% of the available memory.
void require_memory(const std::string& field, const std::string& value, double bytes, const std::string& what);
/// Throws OptionError(field, value, ...) if writing `bytes` to `path` would not fit on its disk.
void require_disk(const std::string& field, const std::string& value, const std::filesystem::path& path, double bytes,
                  const std::string& what);

}  // namespace saunter
