// Numbers in files: format_exact writes the shortest decimal that reads back as the same double.
// Checked against the C library's strtod on a million seeded doubles of every magnitude (and the
// edge cases), and against "%.17g", which always round-trips but is never shorter.
#include "saunter/util/format.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace saunter {
namespace {

double read_back(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  EXPECT_EQ(end, s.c_str() + s.size()) << s;
  return v;
}

TEST(FormatExact, ReadsAsAPersonExpects) {
  EXPECT_EQ(format_exact(0.37149), "0.37149");
  EXPECT_EQ(format_exact(0.1), "0.1");
  EXPECT_EQ(format_exact(0.078), "0.078");
  EXPECT_EQ(format_exact(-1.24226), "-1.24226");
  EXPECT_EQ(format_exact(0.0), "0");
  EXPECT_EQ(format_exact(-0.0), "-0");
  EXPECT_EQ(format_exact(20000.0), "20000");
  EXPECT_EQ(format_exact(1e-5), "1e-05");
  EXPECT_EQ(format_exact(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(format_exact(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(format_exact(0.1 + 0.2), "0.30000000000000004");  // the double that is not 0.3
}

TEST(FormatExact, EveryDoubleReadsBackExactlyAndNeverLonger) {
  std::mt19937_64 rng(29);
  const double edge[] = {std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
                         std::numeric_limits<double>::max(), std::numeric_limits<double>::epsilon(),
                         -std::numeric_limits<double>::max(), 5e-324, 1.7976931348623157e308};
  for (double v : edge) {
    EXPECT_EQ(read_back(format_exact(v)), v) << format_exact(v);
  }
  long shorter = 0;
  for (int i = 0; i < 1000000; ++i) {
    // Uniform bit patterns: every exponent, sign and mantissa, denormals included.
    const std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string s = format_exact(v);
    const double back = read_back(s);
    ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << s;  // bit for bit, the sign of zero too
    char g[40];
    std::snprintf(g, sizeof g, "%.17g", v);
    ASSERT_LE(s.size(), std::strlen(g)) << s << " against " << g;
    shorter += s.size() < std::strlen(g);
  }
  EXPECT_GT(shorter, 0);
  char buf[4];
  EXPECT_EQ(write_shortest(0.37149, buf, sizeof buf), 0u);  // too small a buffer writes nothing
}

}  // namespace
}  // namespace saunter
