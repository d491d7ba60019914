#pragma once
// The options `saunter basin` and `saunter basin-sweep` share: the grid (slice axes, ranges,
// cells, base state), how each start is followed, the cell-mapping settings and the outputs' checks.
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "saunter/analysis/basin_map.hpp"
#include "saunter/analysis/basin_sweep.hpp"

namespace saunter::cli {

struct BasinGridArgs {
  std::string init = "default";   ///< base state: default | a | b | v1,v2,...
  std::string axes;               ///< comma-separated section coordinate names
  std::string dir[3];             ///< direction mode: --dir1 .. --dir3
  std::vector<double> range[3];   ///< --range1 .. --range3: LO HI
  std::optional<double> span[3];  ///< --span1 .. --span3: half-widths around the base
  std::string cells = "100";      ///< N or N1,N2[,N3]
  long steps = 50;
  double convergence_tol = 1e-6;
  int max_period = 8;
  int samples = 3;
  long outside_steps = 10;
  int depth = 5;
  std::optional<double> depth_span;
  int threads = 0;
  std::string method = "direct";

  void add_to(CLI::App& app);
  /// The grid through `base` (checked against the model, flags named in messages).
  analysis::BasinGrid grid(const WalkerModel& model, const StateVector& base) const;
  analysis::FollowOptions follow() const;
  /// --method parsed (the error names the flag).
  analysis::BasinMethod method_kind() const;
};

/// Rewrites a library message's field names into the flags the user typed.
std::string basin_flag_names(std::string msg);

/// Throws std::invalid_argument unless `path` names a file in an existing directory.
void check_output_file(const std::string& flag, const std::string& path);

/// `dir/stem<suffix>` for `dir/stem.ext` (e.g. basin.csv -> basin_attractors.csv).
std::string sibling_path(const std::string& path, const std::string& suffix);

}  // namespace saunter::cli
