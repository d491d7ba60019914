#include "saunter/util/format.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace saunter {

std::string format_g(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits < 1 ? 1 : digits > 17 ? 17 : digits, v);
  return buf;
}

std::size_t write_shortest(double v, char* buf, std::size_t size) {
  // to_chars spells infinities "inf"/"-inf" and NaN "nan" (or "-nan"), as printf does; callers
  // that write NaN as an empty field test for it first.
  const auto r = std::to_chars(buf, buf + size, v);
  return r.ec == std::errc() ? static_cast<std::size_t>(r.ptr - buf) : 0;
}

std::string format_exact(double v) {
  char buf[32];
  return std::string(buf, write_shortest(v, buf, sizeof buf));
}

}  // namespace saunter
