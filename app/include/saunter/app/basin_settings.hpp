#pragma once
/// What the basin jobs (`basin`, `basin-sweep`) share: the grid of starts (slice axes, ranges,
/// cells, base state) and how each start is followed (directly or by cell mapping).
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "saunter/analysis/basin_grid.hpp"
#include "saunter/analysis/basin_map.hpp"
#include "saunter/analysis/basin_sweep.hpp"
#include "saunter/analysis/cell_mapping.hpp"
#include "saunter/app/option_spec.hpp"

namespace saunter::app {

/// The grid as the user names it. Coordinate mode: `axes` (section coordinate names; empty: the
/// first two) with ranges from `range`/`span` or the model's plausible box. Direction mode: `dir`
/// (section-state directions through the base) with `range`/`span` as offsets.
struct BasinGridSpec {
  std::vector<std::string> axes;                                  ///< fields "axes"
  std::array<std::vector<double>, 3> dir;                         ///< "dir1" .. "dir3"
  std::array<std::optional<std::pair<double, double>>, 3> range;  ///< "range1" .. "range3": LO HI
  std::array<std::optional<double>, 3> span;                      ///< "span1" .. "span3": half-widths
  std::vector<long> cells{100};                                   ///< "cells": one count, or one per axis

  /// The grid through `base`; OptionError on the fields above.
  analysis::BasinGrid resolve(const WalkerModel& model, const StateVector& base) const;
};

/// How each start is followed, and the cell-mapping settings.
struct BasinMethodSettings {
  std::string method = "direct";      ///< direct | cell | gcm
  analysis::FollowOptions follow;     ///< steps per start, convergence, longest period
  int samples = 3;                    ///< gcm: sample points per axis and cell
  long outside_steps = 10;            ///< cell mappings: steps an image outside the grid is followed
  int depth = 5;                      ///< cell mappings of a slice: cells along each left-out direction
  std::optional<double> depth_span;   ///< half-width of that box (default: 1/8 of the plausible range)

  /// `method` parsed (OptionError on "method").
  analysis::BasinMethod method_kind() const;
  /// The cell-mapping settings into analysis options that name them alike (CellMappingOptions,
  /// BasinSweepOptions).
  template <class T>
  void set_cell_mapping(T& o) const {
    o.samples = samples;
    o.outside_steps = outside_steps;
    o.depth = depth;
    o.depth_span = depth_span;
  }
};

/// --axes, --dir1..3, --range1..3, --span1..3, --cells: the grid options of both basin jobs.
const OptionSpec<BasinGridSpec>& basin_grid_options_spec();
/// --method, --steps, --convergence-tol, --max-period, --lanes, --samples, --outside-steps,
/// --depth, --depth-span: how both basin jobs follow each start.
const OptionSpec<BasinMethodSettings>& basin_method_options_spec();

/// --init and the grid's and the method's options, what both basin jobs take, for an options
/// struct `O` with the members init, grid and method.
template <class O>
void add_basin_map_options(OptionSpec<O>& s) {
  s.add("init", &O::init,
        "base section state (the fixed coordinates, or the point the plane passes through): default | a | b | "
        "v1,v2,...")
      .also("base");
  s.include(basin_grid_options_spec(), [](O& o) -> BasinGridSpec& { return o.grid; });
  s.include(basin_method_options_spec(), [](O& o) -> BasinMethodSettings& { return o.method; });
}

}  // namespace saunter::app
