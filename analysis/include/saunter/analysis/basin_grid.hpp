#pragma once
/// The grid of a basin map: a 1-3 dimensional box of cells in the section state, either over
/// section coordinates (the others fixed at `base`) or over a plane/box through `base` spanned by
/// given directions. Shared by the direct maps and the cell mappings.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/model/walker_model.hpp"

namespace saunter::analysis {

/// One axis of the grid.
struct BasinAxis {
  /// Coordinate mode: the index of a section coordinate. -1 in direction mode.
  int coordinate = -1;
  /// Direction mode: a direction in the section state (section_dim values, not zero).
  StateVector direction;
  /// Coordinate mode: the range of the coordinate's values; direction mode: of the offset along
  /// `direction` from `base` (in units of the direction vector). lo < hi, both finite.
  double lo = 0.0, hi = 0.0;
  long cells = 0;  ///< cells along the axis, >= 1
};

struct BasinGrid {
  /// Coordinate mode: the values of the coordinates that are not axes (the axes' own entries are
  /// ignored); direction mode: the point the plane passes through. section_dim values.
  StateVector base;
  std::vector<BasinAxis> axes;  ///< 1 to 3 axes, all in one mode

  bool direction_mode() const { return !axes.empty() && axes[0].coordinate < 0; }
  int dim() const { return static_cast<int>(axes.size()); }
  long cell_count() const;
  /// Cells sharing all indices but the first one form a row (the unit of parallel work and of
  /// resuming); rows are numbered by the remaining indices, second axis fastest.
  long row_count() const;
  long row_length() const { return axes.empty() ? 0 : axes[0].cells; }
  /// Cell number of grid indices (first axis fastest) and back.
  long cell(const long* index) const;
  void index(long cell, long* index) const;
  /// Width of a cell along axis k.
  double cell_width(int k) const { return (axes[k].hi - axes[k].lo) / static_cast<double>(axes[k].cells); }
  /// Grid coordinate (coordinate value or offset) of the centre of cell i along axis k.
  double centre(int k, long i) const;
  /// The section state at grid coordinates t (dim() values).
  StateVector point(const double* t) const;
  /// The section state at the centre of a cell.
  StateVector centre_point(long cell) const;
  /// Grid coordinates of a section state: its axis coordinates (coordinate mode) or the
  /// least-squares offsets along the directions (direction mode); the rest of s is projected away.
  void coordinates(const StateVector& s, double* t) const;
  /// The cell containing the projection of s, or nothing if it lies outside the box (or is not finite).
  std::optional<long> locate(const StateVector& s) const;
  /// Axis names for CSV columns: the coordinate names, or u1, u2, u3 in direction mode.
  std::vector<std::string> axis_names(const WalkerModel& model) const;

  /// Throws std::invalid_argument naming the field ("axes", "base", "axis 1 range", "axis 2 cells",
  /// ...) and the allowed values: 1-3 axes (at most section_dim), distinct coordinates or linearly
  /// independent directions, lo < hi finite, 1 <= cells, at most 10^8 cells in all.
  void validate(const WalkerModel& model) const;
  /// The grid as JSON (meta.json, checkpoint parameters): mode, base, and per axis name, coordinate
  /// or direction, lo, hi, cells.
  nlohmann::json to_json(const WalkerModel& model) const;
};

}  // namespace saunter::analysis
