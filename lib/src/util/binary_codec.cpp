#include "saunter/util/binary_codec.hpp"

#include <cstdio>

#include <algorithm>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace saunter {
namespace {

constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::size_t kSectionHeaderBytes = 4 + 8 + 8;
// The payload is read in pieces of this size, so memory follows the bytes actually present.
constexpr std::size_t kReadChunk = std::size_t{1} << 20;

std::string quoted(std::string_view tag) { return "'" + std::string(tag) + "'"; }

// A tag as it appears in a message: printable characters as they are, others as '?'.
std::string printable(const char* p, std::size_t n) {
  std::string s(p, n);
  for (char& c : s)
    if (c < 0x20 || c > 0x7e) c = '?';
  return s;
}

void require_tag(std::string_view tag) {
  if (tag.size() != 4) throw std::logic_error("binary codec: section tag '" + std::string(tag) + "' is not 4 characters");
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ULL;
  return h;
}

std::string fnv1a64_hex(std::string_view text, std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(text.data(), text.size(), h)));
  return buf;
}

// ---- file header ---------------------------------------------------------------------------------

void write_binary_header(std::ostream& os, std::string_view magic, std::uint32_t version) {
  if (magic.size() != 8) throw std::logic_error("binary codec: magic '" + std::string(magic) + "' is not 8 characters");
  char h[24];
  std::memcpy(h, magic.data(), 8);
  std::memcpy(h + 8, &version, 4);
  std::memcpy(h + 12, &kByteOrderMark, 4);
  const std::uint64_t sum = fnv1a64(h, 16);
  std::memcpy(h + 16, &sum, 8);
  if (!os.write(h, sizeof h)) throw std::runtime_error("binary codec: writing to the stream failed");
}

void read_binary_header(std::istream& is, std::string_view magic, std::uint32_t version, std::string_view what) {
  if (magic.size() != 8) throw std::logic_error("binary codec: magic '" + std::string(magic) + "' is not 8 characters");
  char h[24];
  is.read(h, sizeof h);
  if (is.gcount() != static_cast<std::streamsize>(sizeof h))
    throw std::invalid_argument("truncated (no complete file header: " + std::to_string(is.gcount()) + " of 24 bytes)");
  if (std::memcmp(h, magic.data(), 8) != 0) throw std::invalid_argument("not " + std::string(what) + " (bad magic number)");
  std::uint64_t sum;
  std::memcpy(&sum, h + 16, 8);
  if (sum != fnv1a64(h, 16)) throw std::invalid_argument("the file header is corrupt (checksum mismatch)");
  std::uint32_t got_version, mark;
  std::memcpy(&got_version, h + 8, 4);
  std::memcpy(&mark, h + 12, 4);
  if (mark != kByteOrderMark) throw std::invalid_argument("written on a machine of another byte order");
  if (got_version != version)
    throw std::invalid_argument("format version " + std::to_string(got_version) + ", but this saunter reads version " +
                                std::to_string(version) + " only");
}

// ---- writing -------------------------------------------------------------------------------------

SectionWriter::SectionWriter(std::string_view tag) {
  require_tag(tag);
  std::memcpy(tag_, tag.data(), 4);
}

void SectionWriter::bytes(const void* p, std::size_t n) {
  if (n > 0) payload_.append(static_cast<const char*>(p), n);
}

void SectionWriter::string(std::string_view s) {
  pod(static_cast<std::uint64_t>(s.size()));
  bytes(s.data(), s.size());
}

void SectionWriter::write_to(std::ostream& os) const {
  const auto length = static_cast<std::uint64_t>(payload_.size());
  std::uint64_t sum = fnv1a64(tag_, 4);
  sum = fnv1a64(&length, 8, sum);
  sum = fnv1a64(payload_.data(), payload_.size(), sum);
  os.write(tag_, 4);
  os.write(reinterpret_cast<const char*>(&length), 8);
  os.write(reinterpret_cast<const char*>(&sum), 8);
  os.write(payload_.data(), static_cast<std::streamsize>(payload_.size()));
  if (!os) throw std::runtime_error("binary codec: writing section " + quoted(std::string_view(tag_, 4)) + " failed");
}

// ---- reading -------------------------------------------------------------------------------------

SectionReader::SectionReader(std::istream& is, std::string_view tag) : tag_(tag) {
  require_tag(tag);
  char h[kSectionHeaderBytes];
  is.read(h, sizeof h);
  const auto got = static_cast<std::size_t>(is.gcount());
  if (got == 0) throw std::invalid_argument("truncated before section " + quoted(tag));
  if (got != sizeof h) throw std::invalid_argument("section " + quoted(tag) + " is truncated (incomplete section header)");
  if (std::memcmp(h, tag.data(), 4) != 0)
    throw std::invalid_argument("expected section " + quoted(tag) + ", found '" + printable(h, 4) +
                                "' (corrupt, or written by something else)");
  std::uint64_t length, sum;
  std::memcpy(&length, h + 4, 8);
  std::memcpy(&sum, h + 12, 8);
  // Grow the payload only as bytes arrive: a corrupt length fails as truncated, not as a huge allocation.
  while (payload_.size() < length) {
    const std::size_t old = payload_.size();
    const auto chunk = static_cast<std::size_t>(std::min<std::uint64_t>(length - old, kReadChunk));
    payload_.resize(old + chunk);
    is.read(payload_.data() + old, static_cast<std::streamsize>(chunk));
    const auto n = static_cast<std::size_t>(is.gcount());
    if (n != chunk)
      throw std::invalid_argument("section " + quoted(tag) + " is truncated (" + std::to_string(old + n) + " of " +
                                  std::to_string(length) + " bytes)");
  }
  std::uint64_t expected = fnv1a64(h, 12);
  expected = fnv1a64(payload_.data(), payload_.size(), expected);
  if (expected != sum) corrupt("checksum mismatch");
}

void SectionReader::corrupt(const std::string& why) const {
  throw std::invalid_argument("section " + quoted(tag_) + " is corrupt (" + why + ")");
}

void SectionReader::bytes(void* p, std::size_t n) {
  if (n > remaining())
    corrupt("a field of " + std::to_string(n) + " bytes runs past its end, " + std::to_string(remaining()) + " left");
  if (n > 0) std::memcpy(p, payload_.data() + pos_, n);
  pos_ += n;
}

bool SectionReader::flag() {
  const auto v = pod<std::uint8_t>();
  if (v > 1) corrupt("a flag is " + std::to_string(v) + ", not 0 or 1");
  return v != 0;
}

std::string SectionReader::string() {
  const auto n = pod<std::uint64_t>();
  if (n > remaining()) corrupt("a string of " + std::to_string(n) + " bytes runs past its end");
  std::string s(payload_.data() + pos_, static_cast<std::size_t>(n));
  pos_ += static_cast<std::size_t>(n);
  return s;
}

std::uint64_t SectionReader::count(std::size_t min_item_bytes) {
  const auto n = pod<std::uint64_t>();
  if (n > remaining() / std::max<std::size_t>(min_item_bytes, 1))
    corrupt("a count of " + std::to_string(n) + " items does not fit its " + std::to_string(remaining()) + " bytes left");
  return n;
}

void SectionReader::check_dim(std::int64_t n, int fixed, int max) const {
  if (n < 0) corrupt("negative array dimension " + std::to_string(n));
  if (fixed >= 0 && n != fixed) corrupt("array dimension " + std::to_string(n) + ", expected " + std::to_string(fixed));
  if (max >= 0 && n > max) corrupt("array dimension " + std::to_string(n) + " above its bound " + std::to_string(max));
}

std::size_t SectionReader::array_bytes(std::int64_t rows, std::int64_t cols, std::size_t scalar) const {
  // rows * cols * scalar <= remaining(), tested without overflow.
  const auto left = static_cast<std::uint64_t>(remaining()) / scalar;
  const auto r = static_cast<std::uint64_t>(rows), c = static_cast<std::uint64_t>(cols);
  if (c > 0 && r > left / c)
    corrupt("a " + std::to_string(rows) + " x " + std::to_string(cols) + " array does not fit its " +
            std::to_string(remaining()) + " bytes left");
  return static_cast<std::size_t>(r * c) * scalar;
}

void SectionReader::finish() const {
  if (remaining() != 0) corrupt(std::to_string(remaining()) + " bytes left unread");
}

}  // namespace saunter
