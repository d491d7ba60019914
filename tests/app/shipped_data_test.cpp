// The shipped data found at run time (app/shipped_data.hpp): from the build tree, the test program
// finds build/share/saunter, CMake's link to the source data/; SAUNTER_DATA_DIR overrides the
// lookup, and a folder without the data is refused in one line naming it.
#include "saunter/app/shipped_data.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

// Sets SAUNTER_DATA_DIR for one test and restores what was there.
class DataDirEnv {
 public:
  explicit DataDirEnv(const std::string& value) {
    if (const char* old = std::getenv("SAUNTER_DATA_DIR")) old_ = old, had_ = true;
    ::setenv("SAUNTER_DATA_DIR", value.c_str(), 1);
  }
  ~DataDirEnv() {
    if (had_) ::setenv("SAUNTER_DATA_DIR", old_.c_str(), 1);
    else ::unsetenv("SAUNTER_DATA_DIR");
  }

 private:
  std::string old_;
  bool had_ = false;
};

TEST(ShippedData, TheBuildTreeFindsTheSourceData) {
  const DataDirEnv unset("");  // empty: not an override
  EXPECT_EQ(app::shipped_data_dir(), fs::canonical(test::source_dir() / "data"));
  EXPECT_TRUE(fs::is_regular_file(app::shipped_data_path("policies/arc-foot-ddpg-per.json")));
  EXPECT_TRUE(fs::is_regular_file(app::shipped_data_path("models/arc_foot.toml")));
}

TEST(ShippedData, TheEnvironmentOverridesTheLookup) {
  const fs::path data = test::source_dir() / "data";
  const DataDirEnv env(data.string());
  EXPECT_EQ(app::shipped_data_dir(), fs::canonical(data));
}

TEST(ShippedData, AFolderWithoutTheDataIsOneLineNamingIt) {
  const fs::path empty = fs::temp_directory_path() / ("saunter_no_data_" + std::to_string(::getpid()));
  fs::create_directories(empty);
  const DataDirEnv env(empty.string());
  try {
    (void)app::shipped_data_dir();
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find(empty.string()), std::string::npos) << what;
    EXPECT_NE(what.find("SAUNTER_DATA_DIR"), std::string::npos) << what;
  }
  fs::remove_all(empty);
}

}  // namespace
}  // namespace saunter
