#include "saunter/util/format.hpp"

#include <cstdio>

namespace saunter {

std::string format_g(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits < 1 ? 1 : digits > 17 ? 17 : digits, v);
  return buf;
}

}  // namespace saunter
