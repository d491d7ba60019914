#include "gnuplot_script.hpp"

#include "saunter/util/format.hpp"

namespace saunter::app::detail {

std::string gp_str(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : c == '\n' ? std::string("'.\"\\n\".'") : std::string(1, c);
  return q + "'";
}

std::string gp_col(const std::string& name) { return "column(" + gp_str(name) + ")"; }

std::string gp_num(double v) { return format_exact(v); }

std::map<std::string, std::string> gp_row_selectors(const CsvTable& t, const std::string& column) {
  const std::vector<std::string> values = t.distinct(column);
  // What gnuplot 5.4 sees of a field that CsvWriter had to quote.
  auto seen = [](const std::string& v) {
    return v.find_first_of(",\"\n") == std::string::npos ? v : v.substr(0, v.find_first_of(",\"\n"));
  };
  std::map<std::string, int> seen_count;
  for (const auto& v : values) ++seen_count[seen(v)];
  std::map<std::string, std::string> out;
  const std::string field = "strcol(" + gp_str(column) + ")";
  for (const auto& v : values) {
    const std::string s = seen(v);
    if (s == v) {
      out[v] = "(" + field + " eq " + gp_str(v) + ")";
    } else if (seen_count[s] == 1) {
      out[v] = "(" + field + " eq " + gp_str(v) + " || " + field + " eq " + gp_str(s) + ")";
    } else {
      std::string rows = " ";
      for (std::size_t r = 0; r < t.size(); ++r)
        if (t.at(r, column) == v) rows += std::to_string(r) + " ";
      out[v] = "(strstrt(" + gp_str(rows) + ", sprintf(' %d ', column(0))) > 0)";
    }
  }
  return out;
}

}  // namespace saunter::app::detail
