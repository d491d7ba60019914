#pragma once
// Pieces of gnuplot scripts that read saunter's CSV files by column name: string literals, column
// lookups, and row selectors that survive gnuplot 5.4's reading of quoted fields.
#include <map>
#include <string>

#include "csv_table.hpp"

namespace saunter::app::detail {

/// A gnuplot string expression: single-quoted, where only a quote ('') is special; a line break
/// becomes 'a'."\n".'b'.
std::string gp_str(const std::string& s);
/// column('name'): the field of that column as a number (a row whose field is empty is skipped).
std::string gp_col(const std::string& name);
/// A number as gnuplot reads it (17 significant digits).
std::string gp_num(double v);

/// For each distinct value of text column `column`, a gnuplot boolean expression true on exactly
/// the rows holding it. gnuplot 5.4's strcol() stops a quoted field at its first comma or quote
/// ("energy:k=2,ref=0.078" reads as "energy:k=2"): values are compared with that prefix too, and
/// values whose prefixes collide are selected by row number (column(0)) instead.
std::map<std::string, std::string> gp_row_selectors(const CsvTable& table, const std::string& column);

}  // namespace saunter::app::detail
