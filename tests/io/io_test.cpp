#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "saunter/io/csv_writer.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/io/progress_reporter.hpp"
#include "saunter/model/arc_foot_biped.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/parse_number.hpp"
#include "test_support.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("saunter_io_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(ModelFile, ShippedFilesEqualTheBuiltInParameters) {
  for (const auto& [file, name] : {std::pair{"arc_foot.toml", "arc-foot"}, {"compass_gait.toml", "compass-gait"},
                                   {"rimless.toml", "rimless"}}) {
    const ModelPtr from_file = load_model_file(test::source_dir() / "data/models" / file);
    const ModelPtr built_in = make_model(name);
    EXPECT_EQ(from_file->name(), name);
    EXPECT_EQ(from_file->parameters_json(), built_in->parameters_json()) << file;
  }
}

TEST(ModelFile, BadInputIsNamed) {
  const fs::path d = temp_dir();
  auto expect_error = [](const std::function<void()>& fn, const std::string& needle) {
    try {
      fn();
      ADD_FAILURE() << "no error, expected one mentioning " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error([] { make_model("hexapod"); }, "hexapod");
  write(d / "bad_syntax.toml", "model = \"arc-foot\"\n[parameters\nm1 = 1\n");
  expect_error([&] { make_model("arc-foot", d / "bad_syntax.toml"); }, "bad_syntax.toml");
  write(d / "unknown_key.toml", "model = \"arc-foot\"\n[parameters]\nmass = 1\n");
  expect_error([&] { make_model("arc-foot", d / "unknown_key.toml"); }, "mass");
  write(d / "inconsistent.toml", "model = \"arc-foot\"\n[parameters]\nl2 = 0.9\n");
  expect_error([&] { make_model("arc-foot", d / "inconsistent.toml"); }, "l2");
  write(d / "negative.toml", "model = \"arc-foot\"\n[parameters]\nm2 = -2\n");
  expect_error([&] { make_model("arc-foot", d / "negative.toml"); }, "m2");
  write(d / "nan.toml", "model = \"arc-foot\"\n[parameters]\ng = nan\n");
  expect_error([&] { make_model("arc-foot", d / "nan.toml"); }, "g");
  // Parameters above their table would be ignored (the built-in values used): refused by key.
  write(d / "top_level.toml", "model = \"arc-foot\"\nm1 = -1.0\n[parameters]\nm2 = 2\n");
  expect_error([&] { make_model("arc-foot", d / "top_level.toml"); }, "unknown top-level key 'm1'");
  write(d / "top_level_only.toml", "model = \"arc-foot\"\nmass = 3\n");
  expect_error([&] { load_model_file(d / "top_level_only.toml"); }, "'mass'");
  write(d / "other.toml", "model = \"rimless\"\n");
  expect_error([&] { make_model("arc-foot", d / "other.toml"); }, "rimless");
  expect_error([&] { make_model("arc-foot", d / "missing.toml"); }, "missing.toml");
  expect_error([&] { make_model("arc-foot", d); }, "is a directory, not a TOML file");
  expect_error([&] { load_model_file(d); }, "is a directory, not a TOML file");
  // The compass gait is the arc-foot walker with r = 0, but one never stands in for the other.
  const fs::path compass = test::source_dir() / "data/models/compass_gait.toml";
  expect_error([&] { make_model("arc-foot", compass); }, "is for model 'compass-gait', not 'arc-foot'");
  expect_error([&] { make_model("compass-gait", test::source_dir() / "data/models/arc_foot.toml"); },
               "is for model 'arc-foot', not 'compass-gait'");
  fs::remove_all(d);
}

TEST(ModelFile, PartialFileKeepsOtherDefaults) {
  const fs::path d = temp_dir();
  write(d / "heavy_hip.toml", "model = \"arc-foot\"\n[parameters]\nm2 = 3.5\n");
  const ModelPtr m = make_model("arc-foot", d / "heavy_hip.toml");
  EXPECT_EQ(m->parameters_json()["m2"], 3.5);
  EXPECT_EQ(m->parameters_json()["r"], 0.3);
  fs::remove_all(d);
}

TEST(InitialStates, DataFileMatchesTable3) {
  const auto t = test::read_csv(test::source_dir() / "data/initial_states.csv");
  ASSERT_EQ(t.rows.size(), table3_states().size());
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& s = table3_states()[i];
    EXPECT_EQ(t.text(i, "name"), s.name);
    EXPECT_EQ(t.num(i, "theta1"), s.section[0]);
    EXPECT_EQ(t.num(i, "dtheta1"), s.section[1]);
    EXPECT_EQ(t.num(i, "dtheta2"), s.section[2]);
    EXPECT_EQ(t.num(i, "slope"), s.slope);
  }
}

TEST(AtomicFile, NothingAppearsUntilCommit) {
  const fs::path d = temp_dir();
  const fs::path p = d / "out.csv";
  {
    CsvWriter w(p, {"a", "b"});
    w << 1.0 << 0.1;
    w.end_row();
    EXPECT_FALSE(fs::exists(p));
  }  // destroyed without commit: no file, no temporary left behind
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(fs::is_empty(d));
  {
    CsvWriter w(p, {"a", "b"});
    w << 1.0 << 0.1;
    w.end_row();
    w.commit();
  }
  const auto t = test::read_csv(p);
  EXPECT_EQ(t.num(0, "b"), 0.1);  // 17 significant digits round-trip
  std::ofstream(d / "plain_file") << "x";
  EXPECT_THROW(AtomicFile(d / "plain_file" / "x.csv"), IoError);  // a file where its folder must be
  { AtomicFile created(d / "new_dir" / "x.csv"); }                 // a missing folder is created
  EXPECT_TRUE(fs::is_directory(d / "new_dir"));
  fs::remove_all(d);
}

TEST(CsvWriter, RowWidthIsChecked) {
  const fs::path d = temp_dir();
  CsvWriter w(d / "x.csv", {"a", "b"});
  w << 1.0;
  EXPECT_THROW(w.end_row(), std::logic_error);
  fs::remove_all(d);
}

TEST(ParseNumber, StrictAndFinite) {
  EXPECT_EQ(parse_double("0.25", "x"), 0.25);
  EXPECT_EQ(parse_double("-1e-3", "x"), -1e-3);
  EXPECT_THROW(parse_double("0.25abc", "x"), std::invalid_argument);
  EXPECT_THROW(parse_double("", "x"), std::invalid_argument);
  EXPECT_THROW(parse_double("nan", "x"), std::invalid_argument);
  EXPECT_THROW(parse_double("inf", "x"), std::invalid_argument);
  EXPECT_EQ(parse_double_list("1,2.5,-3", "x"), (std::vector<double>{1, 2.5, -3}));
  EXPECT_THROW(parse_double_list("1,,3", "x"), std::invalid_argument);
}

}  // namespace
}  // namespace saunter

namespace saunter {
namespace {

TEST(ProgressReporter, OnANonTerminalWritesWholeLinesAtMostEverySoOften) {
  std::ostringstream every;
  {
    ProgressReporter p(4, "runs", 0, every, ProgressReporter::Mode::log, 0.0);
    p.advance();
    p.advance();
  }
  const std::string s = every.str();
  EXPECT_EQ(s.find('\r'), std::string::npos);
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 3);  // two advances and the end
  EXPECT_EQ(s.rfind("runs 1/4 (25.0%)", 0), 0u) << s;
  std::ostringstream rare;
  {
    ProgressReporter p(4, "runs", 0, rare, ProgressReporter::Mode::log, 3600.0);
    p.advance(4);
  }
  EXPECT_TRUE(rare.str().empty());  // a short job stays silent
}

}  // namespace
}  // namespace saunter
