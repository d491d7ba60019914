// Pieces of gnuplot scripts: string literals, and row selectors that survive gnuplot 5.4's reading
// of quoted CSV fields.
#include <fstream>

#include <gtest/gtest.h>

#include "../../../app/src/detail/gnuplot_script.hpp"
#include "test_support.hpp"

namespace saunter::app::detail {
namespace {

TEST(GnuplotScript, StringLiterals) {
  EXPECT_EQ(gp_str("a b"), "'a b'");
  EXPECT_EQ(gp_str("it's"), "'it''s'");
  EXPECT_EQ(gp_str("a\nb"), "'a'.\"\\n\".'b'");
  EXPECT_EQ(gp_col("slope"), "column('slope')");
  EXPECT_EQ(gp_num(0.1), "0.1");  // the shortest form, as in the CSVs gnuplot compares it with
}

TEST(GnuplotScript, RowSelectorsOfQuotedValues) {
  const test::TempDir dir("gnuplot_script");
  const auto p = dir.path() / "c.csv";
  std::ofstream(p) << "controller,x\npassive,1\n\"energy:k=2,ref=0.078\",2\n\"energy:k=2,ref=0.1\",3\n\"linear:a,b\",4\n";
  const auto sel = gp_row_selectors(CsvTable::read(p), "controller");
  ASSERT_EQ(sel.size(), 4u);
  EXPECT_EQ(sel.at("passive"), "(strcol('controller') eq 'passive')");
  // gnuplot reads "linear:a,b" as "linear:a": the prefix is unique, so it is matched too.
  EXPECT_EQ(sel.at("linear:a,b"), "(strcol('controller') eq 'linear:a,b' || strcol('controller') eq 'linear:a')");
  // Both energy laws read as "energy:k=2": selected by row number instead.
  EXPECT_EQ(sel.at("energy:k=2,ref=0.078"), "(strstrt(' 1 ', sprintf(' %d ', column(0))) > 0)");
  EXPECT_EQ(sel.at("energy:k=2,ref=0.1"), "(strstrt(' 2 ', sprintf(' %d ', column(0))) > 0)");
}

}  // namespace
}  // namespace saunter::app::detail
