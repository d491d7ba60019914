// Checkpoints of long jobs: parameters must match, torn lines and bad rows are dropped, appends
// survive, and the helper's number formatting round-trips.
#include "saunter/io/partial_results.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace saunter {
namespace {

namespace fs = std::filesystem;

class PartialResultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("saunter_partial_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    out_ = dir_ / "run.csv";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, out_;
  std::vector<PartialStream> streams_{{"", {"a", "b"}}, {"side", {"x"}}};
};

TEST_F(PartialResultsTest, AppendedRowsLoadBackAndTornLinesAreDropped) {
  const nlohmann::json params = {{"n", 3}, {"what", "test"}};
  {
    PartialResults p(out_, streams_, {{"parameters", params}}, {{{"1", "2"}}, {}});
    p.append(0, {{"3", "4"}, {"5", "6"}});
    p.append(1, {{"s"}});
  }
  { std::ofstream(PartialResults::path(out_), std::ios::app) << "7,8\n9"; }  // a torn last line
  { std::ofstream(PartialResults::path(out_), std::ios::app) << ""; }
  EXPECT_TRUE(PartialResults::exists(out_, streams_));
  const auto rows = PartialResults::load(out_, streams_, params);
  ASSERT_EQ(rows.size(), 2u);
  const PartialRows expect{{"1", "2"}, {"3", "4"}, {"5", "6"}, {"7", "8"}};
  EXPECT_EQ(rows[0], expect);
  EXPECT_EQ(rows[1], (PartialRows{{"s"}}));
  PartialResults::remove(out_, streams_);
  EXPECT_FALSE(PartialResults::exists(out_, streams_));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(PartialResultsTest, OtherParametersOrNoCheckpointAreOneLineErrors) {
  try {
    PartialResults::load(out_, streams_, {{"n", 3}});
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint"), std::string::npos) << e.what();
  }
  { PartialResults p(out_, streams_, {{"parameters", {{"n", 3}, {"m", 1}}}}); }
  try {
    PartialResults::load(out_, streams_, {{"n", 4}, {"m", 1}});
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("n: 3 there, 4 here"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(PartialNumbers, RoundTrip) {
  for (double v : {0.1, -1.6331256938020737, 1e-300, 12345.678})
    EXPECT_EQ(parse_partial_double(format_partial_double(v), "f"), v);
  EXPECT_TRUE(std::isnan(parse_partial_double(format_partial_double(NAN), "f")));
  EXPECT_EQ(parse_partial_long("-12", "f"), -12);
  EXPECT_THROW(parse_partial_long("1.5", "f"), std::invalid_argument);
  EXPECT_THROW(parse_partial_double("x", "f"), std::invalid_argument);
  EXPECT_EQ(split_partial_line("a,,b"), (std::vector<std::string>{"a", "", "b"}));
}

}  // namespace
}  // namespace saunter
