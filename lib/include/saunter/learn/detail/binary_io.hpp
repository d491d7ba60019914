#pragma once
/// Little binary stream helpers for training checkpoints: fixed-width values, tagged sections and
/// Eigen arrays, with every read checked so a truncated or foreign file is rejected by name.
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace saunter::learn::detail {

template <class T>
void write_pod(std::ostream& os, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <class T>
T read_pod(std::istream& is) {
  static_assert(std::is_trivially_copyable_v<T>);
  T v{};
  if (!is.read(reinterpret_cast<char*>(&v), sizeof(T))) throw std::invalid_argument("checkpoint: truncated file");
  return v;
}

/// A 4-character section tag, so that a stream read out of step fails at once.
inline void write_tag(std::ostream& os, const char (&tag)[5]) { os.write(tag, 4); }
inline void read_tag(std::istream& is, const char (&tag)[5]) {
  char got[4];
  if (!is.read(got, 4)) throw std::invalid_argument("checkpoint: truncated file");
  if (std::memcmp(got, tag, 4) != 0)
    throw std::invalid_argument(std::string("checkpoint: corrupt file (expected section '") + tag + "')");
}

inline void write_string(std::ostream& os, const std::string& s) {
  write_pod(os, static_cast<std::uint64_t>(s.size()));
  os.write(s.data(), static_cast<std::streamsize>(s.size()));
}
inline std::string read_string(std::istream& is, std::uint64_t max_size = 1u << 24) {
  const auto n = read_pod<std::uint64_t>(is);
  if (n > max_size) throw std::invalid_argument("checkpoint: corrupt file (string length)");
  std::string s(n, '\0');
  if (!is.read(s.data(), static_cast<std::streamsize>(n))) throw std::invalid_argument("checkpoint: truncated file");
  return s;
}

/// Any dense Eigen matrix or vector (rows, cols, column-major data).
template <class M>
void write_vector(std::ostream& os, const M& m) {
  write_pod(os, static_cast<std::int64_t>(m.rows()));
  write_pod(os, static_cast<std::int64_t>(m.cols()));
  os.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(sizeof(typename M::Scalar) * m.size()));
}
template <class M>
M read_vector(std::istream& is, std::int64_t max_size = std::int64_t{1} << 34) {
  const auto r = read_pod<std::int64_t>(is);
  const auto c = read_pod<std::int64_t>(is);
  if (r < 0 || c < 0 || (c > 0 && r > max_size / c) || (M::RowsAtCompileTime == 1 && r != 1) ||
      (M::ColsAtCompileTime == 1 && c != 1))
    throw std::invalid_argument("checkpoint: corrupt file (array shape)");
  M m(r, c);
  if (!is.read(reinterpret_cast<char*>(m.data()), static_cast<std::streamsize>(sizeof(typename M::Scalar) * m.size())))
    throw std::invalid_argument("checkpoint: truncated file");
  return m;
}

}  // namespace saunter::learn::detail
