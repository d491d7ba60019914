#pragma once
// The flags `saunter basin` and `saunter basin-sweep` share: the grid (slice axes, ranges, cells,
// base state), how each start is followed, the cell-mapping settings and the thread count.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "saunter/app/basin_settings.hpp"

namespace saunter::cli {

struct BasinFlags {
  std::string axes, dir[3], cells = "100";
  std::vector<double> range[3];
  std::optional<double> span[3];
  int threads = 0;

  /// Registers the grid, follow and cell-mapping flags; `init` receives --init.
  void add_to(CLI::App& app, app::BasinMethodSettings& method, std::string& init);
  /// The grid spec the flags describe (their text parsed; OptionError naming the flag).
  app::BasinGridSpec grid() const;
  /// Flags whose names differ from their option fields.
  static std::map<std::string, std::string> flag_of();
};

}  // namespace saunter::cli
