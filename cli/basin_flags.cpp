#include "basin_flags.hpp"

#include <cmath>

#include "saunter/util/option_error.hpp"
#include "saunter/util/parse_number.hpp"

namespace saunter::cli {

void BasinFlags::add_to(CLI::App& app, app::BasinMethodSettings& m, std::string& init) {
  app.add_option("--init", init,
                 "base section state (the fixed coordinates, or the point the plane passes through): "
                 "default | a | b | v1,v2,...")
      ->capture_default_str();
  app.add_option("--axes", axes, "slice axes: 1-3 section coordinate names, comma-separated (default: the first two)");
  for (int k = 0; k < 3; ++k) {
    const std::string n = std::to_string(k + 1);
    app.add_option("--dir" + n, dir[k], "direction mode: axis " + n + " along this section-state direction v1,v2,...");
    app.add_option("--range" + n, range[k], "axis " + n + " range LO HI (coordinate values; offsets in direction mode)")
        ->expected(2)
        ->allow_extra_args(false);
    app.add_option("--span" + n, span[k],
                   "axis " + n + " range base -H .. base +H (offsets -H .. H in direction mode)");
  }
  app.add_option("--cells", cells, "cells per axis: N (all axes) or N1,N2[,N3]")->capture_default_str();
  app.add_option("--steps", m.follow.max_steps, "steps walked per start at most")->capture_default_str();
  app.add_option("--convergence-tol", m.follow.convergence_tol,
                 "converged: max-norm distance of the section state to a point of an attractor's orbit below this")
      ->capture_default_str();
  app.add_option("--max-period", m.follow.max_period, "longest gait period detected by recurrence")->capture_default_str();
  app.add_option("--lanes", m.follow.lanes,
                 "walkers stepped together on SIMD lanes, in direct maps and cell mappings (0: auto, the widest "
                 "that pays here; 1: one at a time, the scalar reference; passive arc-foot maps only)")
      ->capture_default_str();
  app.add_option("--samples", m.samples, "gcm: sample points per axis and cell")->capture_default_str();
  app.add_option("--outside-steps", m.outside_steps, "cell mapping: steps an image outside the grid is followed")
      ->capture_default_str();
  app.add_option("--depth", m.depth,
                 "cell mapping of a slice: cells along each left-out section direction of the box the slice is "
                 "embedded in (odd; 0: project images onto the slice)")
      ->capture_default_str();
  app.add_option("--depth-span", m.depth_span,
                 "half-width of that box along each left-out direction (default: 1/8 of the model's plausible range)");
  app.add_option("--threads", threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_option("--method", m.method, "direct | cell (simple cell mapping) | gcm (generalized cell mapping)")
      ->capture_default_str();
}

app::BasinGridSpec BasinFlags::grid() const {
  app::BasinGridSpec g;
  if (!axes.empty()) g.axes = split_commas(axes);
  for (int k = 0; k < 3; ++k) {
    const std::string n = std::to_string(k + 1);
    if (!dir[k].empty()) g.dir[static_cast<std::size_t>(k)] = parse_double_list(dir[k], "--dir" + n);
    if (!range[k].empty()) {
      if (!(std::isfinite(range[k][0]) && std::isfinite(range[k][1])))
        throw OptionError("--range" + n, "", "bounds must be finite numbers");
      g.range[static_cast<std::size_t>(k)] = std::make_pair(range[k][0], range[k][1]);
    }
    g.span[static_cast<std::size_t>(k)] = span[k];
  }
  g.cells.clear();
  for (double v : parse_double_list(cells, "--cells")) {
    if (!(v >= 1.0 && v == std::floor(v) && v <= 1e8))
      throw OptionError("--cells", cells, "each count must be a whole number in [1, 100000000]");
    g.cells.push_back(static_cast<long>(v));
  }
  return g;
}

std::map<std::string, std::string> BasinFlags::flag_of() {
  return {{"max_steps", "--steps"}, {"base", "--init"}};
}

}  // namespace saunter::cli
