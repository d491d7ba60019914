// Checkpoints of long jobs: parameters must match, torn lines are dropped, damaged lines and
// streams of other runs are refused, appends survive, and the number formatting round-trips.
#include "saunter/io/partial_results.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>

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
  { std::ofstream(PartialResults::path(out_), std::ios::app) << "7,8"; }  // a torn last line
  EXPECT_TRUE(PartialResults::exists(out_, streams_));
  const auto rows = PartialResults::load(out_, streams_, params);
  ASSERT_EQ(rows.size(), 2u);
  const PartialRows expect{{"1", "2"}, {"3", "4"}, {"5", "6"}};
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

// A difference deep inside a long object is named by its path and shown itself, not cut off in
// the object's first characters; a meta.json whose JSON is broken says so (not "not a checkpoint
// description").
TEST_F(PartialResultsTest, ADeepDifferenceIsNamedByItsPathAndBrokenJsonIsSaidToBeBroken) {
  const nlohmann::json theirs = {{"model", {{"name", "arc-foot"}, {"parameters", {{"m1", 1.0}, {"note", std::string(90, 'x')}}}}},
                                 {"method", {{"follow", {{"max_steps", 60}, {"tolerance", 1e-6}}}}}};
  { PartialResults p(out_, streams_, {{"parameters", theirs}}); }
  nlohmann::json ours = theirs;
  ours["method"]["follow"]["max_steps"] = 80;
  try {
    PartialResults::load(out_, streams_, ours);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(method.follow.max_steps: 60 there, 80 here)"), std::string::npos) << e.what();
  }
  ours = theirs;
  ours["model"]["parameters"]["m1"] = 2.0;
  ours["model"]["parameters"]["extra"] = 1;
  try {
    PartialResults::load(out_, streams_, ours);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(model.parameters.extra: none there, 1 here)"), std::string::npos) << e.what();
  }
  const fs::path meta = PartialResults::meta_path(out_);
  std::ofstream(meta, std::ios::trunc) << "{\"parameters\": {\"n\": 3,}";
  try {
    PartialResults::load(out_, streams_, theirs);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(meta.string() + ": not valid JSON (at byte "), std::string::npos) << m;
    EXPECT_EQ(m.find("not a checkpoint description"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary | std::ios::trunc) << text; }

void expect_refused(const fs::path& out, const std::vector<PartialStream>& streams, const nlohmann::json& params,
                    const std::string& needle) {
  try {
    PartialResults::load(out, streams, params);
    ADD_FAILURE() << "a damaged checkpoint was loaded";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST_F(PartialResultsTest, AFlippedDigitAnEditedLineOrAnotherRunsStreamIsRefused) {
  const nlohmann::json params = {{"n", 3}};
  { PartialResults p(out_, streams_, {{"parameters", params}}, {{{"0.125", "2"}, {"0.25", "3"}}, {{"s"}}}); }
  const fs::path main = PartialResults::path(out_), side = PartialResults::path(out_, "side");
  const std::string good = slurp(main);
  ASSERT_EQ(PartialResults::load(out_, streams_, params)[0].size(), 2u);

  std::string flipped = good;
  flipped[flipped.find("0.25")] = '9';  // "9.25": a digit flipped in a row
  spit(main, flipped);
  expect_refused(out_, streams_, params, "line 3 is corrupt");

  std::string dropped_field = good;
  dropped_field.erase(dropped_field.find("0.125"), 6);  // a field removed: the line no longer checks
  spit(main, dropped_field);
  expect_refused(out_, streams_, params, "line 2 is corrupt");
  spit(main, good);

  // The side stream of a run with other parameters, put beside this run's meta.json.
  const fs::path other = dir_ / "other.csv";
  { PartialResults p(other, streams_, {{"parameters", {{"n", 4}}}}, {{}, {{"s"}}}); }
  spit(side, slurp(PartialResults::path(other, "side")));
  expect_refused(out_, streams_, params, "another run");
}

// A file-size limit stands in for a full disk: the streams fit, the meta.json (written last) does not.
// A new checkpoint is removed again (a lone stream would block the rerun: "add --resume", then "no
// checkpoint to resume"); a resumed one keeps what it had.
TEST_F(PartialResultsTest, ANewCheckpointThatCannotBeWrittenWholeLeavesNothing) {
  const nlohmann::json params = {{"n", 1}};
  const nlohmann::json big_meta = {{"parameters", params}, {"command", std::string(1 << 16, 'p')}};
  const std::vector<PartialStream> big_stream{{"", {"a", "b"}}, {"side", {std::string(1 << 16, 'x')}}};
  const auto attempt = [&](const std::vector<PartialStream>& streams, const nlohmann::json& meta,
                           const std::vector<PartialRows>& initial) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit old{};
    ::getrlimit(RLIMIT_FSIZE, &old);
    rlimit small = old;
    small.rlim_cur = 4096;
    ::setrlimit(RLIMIT_FSIZE, &small);
    std::string error;
    try {
      PartialResults p(out_, streams, meta, initial);
    } catch (const std::exception& e) {
      error = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    ::signal(SIGXFSZ, SIG_DFL);
    return error;
  };
  // The meta.json does not fit, then a stream does not (the meta.json would have).
  EXPECT_NE(attempt(streams_, big_meta, {{}, {}}).find(PartialResults::meta_path(out_).string()), std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir_)) << "a part of the checkpoint was left";
  EXPECT_NE(attempt(big_stream, {{"parameters", params}}, {}).find(PartialResults::path(out_, "side").string()),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir_)) << "a part of the checkpoint was left";

  { PartialResults p(out_, streams_, {{"parameters", params}}, {{{"1", "2"}}, {}}); }
  EXPECT_FALSE(attempt(streams_, big_meta, {{{"1", "2"}}, {}}).empty());
  EXPECT_EQ(PartialResults::load(out_, streams_, params), (std::vector<PartialRows>{{{"1", "2"}}, {}}));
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
