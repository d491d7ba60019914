#include "saunter/util/resources.hpp"

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "saunter/util/option_error.hpp"

namespace saunter {
namespace {

// Sets an environment variable for the lifetime of the object.
struct ScopedEnv {
  const char* name;
  ScopedEnv(const char* n, const char* v) : name(n) { ::setenv(n, v, 1); }
  ~ScopedEnv() { ::unsetenv(name); }
};

TEST(Resources, FormatsBytesInDecimalUnits) {
  EXPECT_EQ(format_bytes(80), "80 bytes");
  EXPECT_EQ(format_bytes(12e3), "12 kB");
  EXPECT_EQ(format_bytes(340e6), "340 MB");
  EXPECT_EQ(format_bytes(1.25e9), "1.2 GB");
  EXPECT_EQ(format_bytes(6e12), "6.0 TB");
}

TEST(Resources, TheMachineHasSomeMemoryAndDisk) {
  EXPECT_GT(available_memory(), 1u << 20);
  EXPECT_GT(free_disk(std::filesystem::temp_directory_path() / "no/such/folder/file.csv"), 0u);
}

TEST(Resources, RequestsBeyondTheLimitAreRefusedWithTheSizeAndTheField) {
  const ScopedEnv mem("SAUNTER_MEMORY_LIMIT", "1000000000");
  const ScopedEnv disk("SAUNTER_DISK_LIMIT", "5000000");
  EXPECT_EQ(available_memory(), 1000000000u);
  EXPECT_NO_THROW(require_memory("steps", "10", 0.7e9, "the record"));
  try {
    require_memory("steps", "2000000000", 3e9, "the walk's record");
    FAIL() << "3 GB passed a 1 GB limit";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "steps");
    const std::string m = e.what();
    EXPECT_NE(m.find("3.0 GB"), std::string::npos) << m;
    EXPECT_NE(m.find("1.0 GB"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(require_disk("out", "x.csv", "x.csv", 4e6, "the CSV"));
  EXPECT_THROW(require_disk("out", "x.csv", "x.csv", 6e6, "the CSV"), OptionError);
}

}  // namespace
}  // namespace saunter
