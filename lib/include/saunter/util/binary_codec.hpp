#pragma once
/// The one binary codec of saunter's checkpoints: a file header (magic, format version, byte order)
/// followed by tagged sections, each with its payload length and an FNV-1a 64 checksum that is
/// verified before any field of the section is interpreted. Every read is checked and every size is
/// bounded by what is left of its section before anything is allocated, so a truncated, bit-flipped
/// or foreign file is refused with a one-line std::invalid_argument naming the section, never read
/// into a wrong state.
///
/// Layout (native byte order, recorded in the header and checked):
///   header   char magic[8], u32 format version, u32 byte-order mark 0x01020304,
///            u64 FNV-1a 64 of the 16 bytes before it
///   section  char tag[4], u64 payload length, u64 FNV-1a 64 of (tag, length, payload), payload
/// Fields inside a payload are written and read in the same order by the owner of the section; the
/// codec adds no per-field framing except for strings (u64 length) and arrays (shape and scalar size).
///
/// Eigen arrays go through small templates on any dense Eigen type, so this header includes no Eigen.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iosfwd>
#include <string>
#include <string_view>
#include <type_traits>

namespace saunter {

inline constexpr std::uint64_t kFnv1a64Offset = 0xcbf29ce484222325ULL;
/// FNV-1a 64 of n bytes, continuing from `h` (the offset basis for a fresh hash).
std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = kFnv1a64Offset);
/// The same of `text` as 16 lowercase hex digits (checksums and names in text files).
std::string fnv1a64_hex(std::string_view text, std::uint64_t h = kFnv1a64Offset);

/// Writes the file header: `magic` must have exactly 8 characters.
void write_binary_header(std::ostream& os, std::string_view magic, std::uint32_t version);
/// Reads and checks the file header. `what` names the kind of file in messages ("a saunter training
/// checkpoint"). Throws std::invalid_argument on a truncated or corrupt header, another magic number,
/// another format version or another byte order.
void read_binary_header(std::istream& is, std::string_view magic, std::uint32_t version, std::string_view what);

/// One section being written: fields are appended to an in-memory payload, and write_to() emits the
/// header (tag, length, checksum) and the payload.
class SectionWriter {
 public:
  /// `tag`: exactly 4 characters (a std::logic_error otherwise: a bug of the caller).
  explicit SectionWriter(std::string_view tag);

  void bytes(const void* p, std::size_t n);
  /// Any trivially copyable value, byte for byte.
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof(T));
  }
  /// A bool as one byte (0 or 1, checked on reading).
  void flag(bool b) { pod(static_cast<std::uint8_t>(b ? 1 : 0)); }
  /// u64 length, then the characters.
  void string(std::string_view s);
  /// Any dense Eigen matrix or vector: i64 rows, i64 cols, u32 scalar size, then the coefficients in
  /// the type's storage order (read it back as the same type).
  template <class M>
  void array(const M& m) {
    const auto& plain = m.eval();  // a plain object (a reference for one that is already)
    using Scalar = typename std::decay_t<decltype(plain)>::Scalar;
    static_assert(std::is_trivially_copyable_v<Scalar>);
    pod(static_cast<std::int64_t>(plain.rows()));
    pod(static_cast<std::int64_t>(plain.cols()));
    pod(static_cast<std::uint32_t>(sizeof(Scalar)));
    bytes(plain.data(), sizeof(Scalar) * static_cast<std::size_t>(plain.size()));
  }

  /// Room for a payload of n bytes (a large section then grows without copies).
  void reserve(std::size_t n) { payload_.reserve(n); }
  std::size_t size() const { return payload_.size(); }
  /// Emits the section; throws std::runtime_error if the stream fails.
  void write_to(std::ostream& os) const;

 private:
  char tag_[4];
  std::string payload_;
};

/// The next section of a stream, read whole and verified (tag, length, checksum) on construction;
/// its fields are then read in order from memory. Every error is a std::invalid_argument whose
/// message names the section: "section 'ACTR' is corrupt (checksum mismatch)".
class SectionReader {
 public:
  /// Reads the next section, which must be tagged `tag` (4 characters). The payload is read in
  /// chunks, so a corrupt length on a short stream fails as truncated without a huge allocation.
  SectionReader(std::istream& is, std::string_view tag);

  void bytes(void* p, std::size_t n);
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    bytes(&v, sizeof(T));
    return v;
  }
  /// A bool written by SectionWriter::flag.
  bool flag();
  /// A string written by SectionWriter::string (its length bounded by the rest of the section).
  std::string string();
  /// An array written by SectionWriter::array as the same type M. Its shape must fit M (fixed or
  /// bounded dimensions) and its data the rest of the section, checked before allocating.
  template <class M>
  M array() {
    using Scalar = typename M::Scalar;
    const auto rows = pod<std::int64_t>();
    const auto cols = pod<std::int64_t>();
    const auto scalar = pod<std::uint32_t>();
    if (scalar != sizeof(Scalar)) corrupt("array of " + std::to_string(scalar) + "-byte scalars, expected " + std::to_string(sizeof(Scalar)));
    check_dim(rows, M::RowsAtCompileTime, M::MaxRowsAtCompileTime);
    check_dim(cols, M::ColsAtCompileTime, M::MaxColsAtCompileTime);
    const std::size_t n = array_bytes(rows, cols, sizeof(Scalar));
    M m;
    if constexpr (M::SizeAtCompileTime < 0) m.resize(rows, cols);
    bytes(m.data(), n);
    return m;
  }
  /// A u64 count of items that each take at least `min_item_bytes` (>= 1) of the rest of the
  /// section, so a loop over them cannot run past it or allocate for more.
  std::uint64_t count(std::size_t min_item_bytes);

  std::size_t remaining() const { return payload_.size() - pos_; }
  const std::string& tag() const { return tag_; }
  /// Throws unless every byte of the payload has been read (a longer section is not ours).
  void finish() const;
  /// Throws std::invalid_argument "section 'TAG' is corrupt (<why>)".
  [[noreturn]] void corrupt(const std::string& why) const;

 private:
  void check_dim(std::int64_t n, int fixed, int max) const;
  std::size_t array_bytes(std::int64_t rows, std::int64_t cols, std::size_t scalar) const;

  std::string tag_;
  std::string payload_;
  std::size_t pos_ = 0;
};

}  // namespace saunter
