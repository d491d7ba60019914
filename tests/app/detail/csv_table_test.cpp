// Reading saunter's CSV files back by column name (what the plot job's figures are built from).
#include <fstream>

#include <gtest/gtest.h>

#include "../../../app/src/detail/csv_table.hpp"
#include "test_support.hpp"

namespace saunter::app::detail {
namespace {

namespace fs = std::filesystem;

fs::path write(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "t.csv";
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

TEST(CsvTable, QuotedFieldsAndColumnsByName) {
  const test::TempDir dir("csv_table");
  const CsvTable t = CsvTable::read(write(dir.path(), "controller,slope,note\r\n\"energy:k=2,ref=0.078\",0.04,\"a \"\"b\"\"\nc\"\npassive,,x\n"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.header(), (std::vector<std::string>{"controller", "slope", "note"}));
  EXPECT_EQ(t.at(0, "controller"), "energy:k=2,ref=0.078");
  EXPECT_EQ(t.at(0, "note"), "a \"b\"\nc");
  EXPECT_EQ(t.number(0, "slope"), 0.04);
  EXPECT_FALSE(t.number(1, "slope"));  // empty
  EXPECT_FALSE(t.number(1, "note"));   // not a number
  EXPECT_EQ(t.at(1, "no_such_column"), "");
  EXPECT_EQ(t.distinct("controller"), (std::vector<std::string>{"energy:k=2,ref=0.078", "passive"}));
  EXPECT_TRUE(t.any_number("slope"));
  EXPECT_FALSE(t.any_number("controller"));
}

TEST(CsvTable, RefusesWhatIsNotATableNamingTheFile) {
  const test::TempDir dir("csv_table_bad");
  for (const char* text : {"", "a,b\n1,2,3\n", "a,b\n\"1,2\n"}) {
    try {
      (void)CsvTable::read(write(dir.path(), text));
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("t.csv"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace saunter::app::detail
