// app::ResultTable: the columns a CSV holds, written as the CSVs always were (every digit that
// reads back, a missing value as an empty field, booleans as true/false or blank where they do not
// apply), with the multiplier and state columns named in one place; several files of a run are
// renamed into place together.
#include "saunter/app/result_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.hpp"

namespace saunter::app {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ResultTable, WritesTheCsvColumnByColumn) {
  ResultTable t;
  t.add("id", std::vector<long>{1, 2});
  t.add("x", std::vector<double>{0.1, NAN});
  StateVector a(2), b(1);
  a << 1.5, -2.0;
  b << 3.0;
  t.add_states({"theta1", "dtheta1"}, {a, b});
  t.add("stable", std::vector<bool>{true, false});
  t.add_multipliers({{{0.5, -0.25}, {0.125, 0.0}}, {}}, 2);
  t.add("note", std::vector<std::string>{"", "a, b"});
  EXPECT_EQ(t.rows(), 2u);
  const test::TempDir tmp("result_table");
  const fs::path dir = tmp.path();
  t.write_csv(dir / "t.csv");
  EXPECT_EQ(read(dir / "t.csv"),
            "id,x,theta1,dtheta1,stable,mult_re_1,mult_im_1,mult_re_2,mult_im_2,note\n"
            "1,0.1,1.5,-2,true,0.5,-0.25,0.125,0,\n"
            "2,,3,,false,,,,,\"a, b\"\n");
}

TEST(ResultTable, BooleansThatDoNotApplyToEveryRowAreBlanksAndNulls) {
  ResultTable t;
  t.add("settled", std::vector<std::optional<bool>>{true, std::nullopt, false});
  const test::TempDir tmp("result_table_optional");
  t.write_csv(tmp.path() / "t.csv");
  EXPECT_EQ(read(tmp.path() / "t.csv"), "settled\ntrue\n\nfalse\n");
  EXPECT_EQ(t.row_json(0, {"settled"})["settled"], true);
  EXPECT_TRUE(t.row_json(1, {"settled"})["settled"].is_null());
  EXPECT_EQ(t.row_json(2, {"settled"})["settled"], false);
}

TEST(ResultTable, ColumnsOfDifferentLengthsAreOurBug) {
  ResultTable t;
  t.add("a", std::vector<long>{1, 2});
  t.add("b", std::vector<double>{1.0});
  const test::TempDir tmp("result_table_bad");
  const fs::path dir = tmp.path();
  EXPECT_THROW(t.write_csv(dir / "t.csv"), std::logic_error);
  EXPECT_FALSE(fs::exists(dir / "t.csv"));
}

TEST(ResultTable, ASetOfFilesIsRenamedIntoPlaceOnlyWhenEveryOneIsWritten) {
  ResultTable good, bad;
  good.add("a", std::vector<long>{1});
  bad.add("a", std::vector<long>{1, 2});
  bad.add("b", std::vector<long>{1});
  const test::TempDir tmp("result_table_set");
  const fs::path dir = tmp.path();
  EXPECT_THROW(ResultTable::write_csvs({{&good, dir / "first.csv"}, {&bad, dir / "second.csv"}}), std::logic_error);
  EXPECT_FALSE(fs::exists(dir / "first.csv"));  // not renamed: the set failed
  ResultTable::write_csvs({{&good, dir / "first.csv"}, {&good, dir / "second.csv"}});
  EXPECT_EQ(read(dir / "first.csv"), "a\n1\n");
  EXPECT_EQ(read(dir / "second.csv"), "a\n1\n");
}

}  // namespace
}  // namespace saunter::app
