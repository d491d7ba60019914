#include "fuzz_support.hpp"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include "saunter/util/binary_codec.hpp"

namespace saunter::fuzz {

bool verbose() {
  static const bool v = std::getenv("SAUNTER_FUZZ_VERBOSE") != nullptr;
  return v;
}

std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("saunter-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto p = dir / name;
  std::ofstream os(p, std::ios::binary | std::ios::trunc);
  os.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!os) throw std::runtime_error("fuzz: cannot write " + p.string());
  return p;
}

std::string reseal_checkpoint(std::string b) {
  // header: magic[8], u32 version, u32 byte order, u64 FNV-1a of the 16 bytes before it
  if (b.size() < 24) return b;
  const std::uint64_t h = fnv1a64(b.data(), 16);
  std::memcpy(&b[16], &h, 8);
  // sections: tag[4], u64 length, u64 FNV-1a of (tag, length, payload), payload
  std::size_t pos = 24;
  while (pos + 20 <= b.size()) {
    std::uint64_t len = 0;
    std::memcpy(&len, &b[pos + 4], 8);
    const std::size_t avail = b.size() - (pos + 20);
    const std::size_t n = len < avail ? static_cast<std::size_t>(len) : avail;
    std::uint64_t c = fnv1a64(&b[pos], 12);
    c = fnv1a64(&b[pos + 20], n, c);
    std::memcpy(&b[pos + 12], &c, 8);
    pos += 20 + n;
  }
  return b;
}

}  // namespace saunter::fuzz
