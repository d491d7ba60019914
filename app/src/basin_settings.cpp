#include "saunter/app/basin_settings.hpp"

#include <algorithm>
#include <cmath>

#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::app {
namespace {

std::string names_list(const WalkerModel& m) {
  std::string s;
  for (const auto& n : m.section_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

template <class T>
std::string joined(const std::vector<T>& v) {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s += ',';
    if constexpr (std::is_same_v<T, std::string>) s += x;
    else if constexpr (std::is_floating_point_v<T>) s += format_g(x);
    else s += std::to_string(x);
  }
  return s;
}

// Direction mode: dir1, then dir2, then dir3, each a nonzero section-state direction.
std::vector<analysis::BasinAxis> direction_axes(const std::array<std::vector<double>, 3>& dir,
                                                const WalkerModel& model) {
  const int sd = model.section_dim();
  int n = 0;
  while (n < 3 && !dir[static_cast<std::size_t>(n)].empty()) ++n;
  for (int k = n; k < 3; ++k)
    if (!dir[static_cast<std::size_t>(k)].empty())
      throw OptionError("dir" + std::to_string(k + 1), "", "given without {dir" + std::to_string(k) + "}");
  std::vector<analysis::BasinAxis> out;
  for (int k = 0; k < n; ++k) {
    const std::string field = "dir" + std::to_string(k + 1);
    const std::vector<double>& v = dir[static_cast<std::size_t>(k)];
    if (static_cast<int>(v.size()) != sd)
      throw OptionError(field, "", "model " + model.name() + " takes " + std::to_string(sd) + " values (" +
                                       names_list(model) + "), got " + std::to_string(v.size()));
    analysis::BasinAxis a;
    a.direction.resize(sd);
    for (int i = 0; i < sd; ++i) a.direction[i] = v[static_cast<std::size_t>(i)];
    if (a.direction.cwiseAbs().maxCoeff() == 0.0) throw OptionError(field, "", "the direction must not be zero");
    out.push_back(a);
  }
  return out;
}

// Coordinate mode: the named section coordinates (default: the first two), each once.
std::vector<analysis::BasinAxis> coordinate_axes(const std::vector<std::string>& axes, const WalkerModel& model) {
  const int sd = model.section_dim();
  const auto names = model.section_names();
  const std::vector<std::string> ax =
      axes.empty() ? std::vector<std::string>(names.begin(), names.begin() + std::min(2, sd)) : axes;
  if (ax.size() > 3 || static_cast<int>(ax.size()) > sd)
    throw OptionError("axes", joined(axes), "at most " + std::to_string(std::min(3, sd)) +
                                                " section coordinates of model " + model.name() + " (" +
                                                names_list(model) + ")");
  std::vector<analysis::BasinAxis> out;
  for (const std::string& n : ax) {
    const auto it = std::find(names.begin(), names.end(), n);
    if (it == names.end())
      throw OptionError("axes", "", "'" + n + "' is not a section coordinate of model " + model.name() + " (" +
                                        names_list(model) + ")");
    analysis::BasinAxis a;
    a.coordinate = static_cast<int>(it - names.begin());
    for (const auto& b : out)
      if (b.coordinate == a.coordinate) throw OptionError("axes", "", "'" + n + "' is given twice");
    out.push_back(a);
  }
  return out;
}

// Axis k (0-based) is not in a grid of `dim` axes: a span or range given for it is refused.
void refuse_range_beyond_grid(int k, int dim, const std::optional<std::pair<double, double>>& range,
                              const std::optional<double>& span) {
  const std::string rfield = "range" + std::to_string(k + 1), sfield = "span" + std::to_string(k + 1);
  if (span) throw OptionError(sfield, "", "the grid has only " + std::to_string(dim) + " axes");
  if (range) throw OptionError(rfield, "", "the grid has only " + std::to_string(dim) + " axes");
}

// The bounds of axis k (0-based): its span about the base, its range, or the plausible box.
void set_axis_range(analysis::BasinAxis& a, int k, const std::optional<std::pair<double, double>>& range,
                    const std::optional<double>& span, bool directions, const StateVector& base,
                    const SectionBox& box) {
  const std::string rfield = "range" + std::to_string(k + 1), sfield = "span" + std::to_string(k + 1);
  if (span) {
    if (range) throw OptionError(sfield, "", "{" + sfield + "} and {" + rfield + "} exclude each other");
    const double h = *span;  // > 0: basin_grid_options_spec()
    const double c = directions ? 0.0 : base[a.coordinate];
    a.lo = c - h;
    a.hi = c + h;
  } else if (!range) {
    if (directions)
      throw OptionError(rfield, "", "LO HI (or {" + sfield + "} H) is required in direction mode");
    a.lo = box.lo[a.coordinate];
    a.hi = box.hi[a.coordinate];
  } else {
    a.lo = range->first;
    a.hi = range->second;
    if (!(std::isfinite(a.lo) && std::isfinite(a.hi))) throw OptionError(rfield, "", "bounds must be finite numbers");
    if (!(a.lo < a.hi))
      throw OptionError(rfield, format_g(a.lo) + " " + format_g(a.hi), "the range is empty; LO must be below HI");
  }
}

// The cells of each axis: one count for all, or one per axis.
void set_cells(analysis::BasinGrid& g, const std::vector<long>& cells) {
  if (cells.size() != 1 && static_cast<int>(cells.size()) != g.dim())
    throw OptionError("cells", joined(cells), "give one count or one per axis (" + std::to_string(g.dim()) + ")");
  for (int k = 0; k < g.dim(); ++k) {
    const long v = cells[cells.size() == 1 ? 0 : static_cast<std::size_t>(k)];  // in range: basin_grid_options_spec()
    g.axes[static_cast<std::size_t>(k)].cells = v;
  }
}

}  // namespace

analysis::BasinMethod BasinMethodSettings::method_kind() const { return analysis::parse_basin_method(method); }

const OptionSpec<BasinGridSpec>& basin_grid_options_spec() {
  static const OptionSpec<BasinGridSpec> spec = [] {
    using G = BasinGridSpec;
    OptionSpec<G> s;
    s.add("axes", &G::axes, "slice axes: 1-3 section coordinate names, comma-separated (default: the first two)");
    for (std::size_t k = 0; k < 3; ++k) {
      const std::string n = std::to_string(k + 1);
      s.add_ref("dir" + n, [k](G& g) -> std::vector<double>& { return g.dir[k]; },
                "direction mode: axis " + n + " along this section-state direction v1,v2,...");
      s.add_ref("range" + n, [k](G& g) -> std::optional<std::pair<double, double>>& { return g.range[k]; },
                "axis " + n + " range LO HI (coordinate values; offsets in direction mode)");
      s.add_ref("span" + n, [k](G& g) -> std::optional<double>& { return g.span[k]; },
                "axis " + n + " range base -H .. base +H (offsets -H .. H in direction mode)")
          .above(0);
    }
    s.add("cells", &G::cells, "cells per axis: N (all axes) or N1,N2[,N3]")
        .in(1, 100'000'000)
        .refused_as("each count must be a whole number in [1, 100000000]");
    return s;
  }();
  return spec;
}

const OptionSpec<BasinMethodSettings>& basin_method_options_spec() {
  static const OptionSpec<BasinMethodSettings> spec = [] {
    using M = BasinMethodSettings;
    OptionSpec<M> s;
    // The follow ranges are FollowOptions::validate's (the analysis layer checks its own options).
    s.add_ref("steps", [](M& m) -> long& { return m.follow.max_steps; }, "steps walked per start at most")
        .also("max_steps");
    s.add_ref("convergence_tol", [](M& m) -> double& { return m.follow.convergence_tol; },
              "converged: max-norm distance of the section state to a point of an attractor's orbit below this");
    s.add_ref("max_period", [](M& m) -> int& { return m.follow.max_period; }, "longest gait period detected by recurrence");
    s.add_ref("lanes", [](M& m) -> int& { return m.follow.lanes; },
              "walkers stepped together on SIMD lanes, in direct maps and cell mappings (0: auto, 8 on every SIMD "
              "target, so that maps agree across machines; 1: one at a time, the scalar reference; passive arc-foot maps only)");
    s.add("samples", &M::samples, "gcm: sample points per axis and cell");
    s.add("outside_steps", &M::outside_steps, "cell mapping: steps an image outside the grid is followed");
    s.add("depth", &M::depth,
          "cell mapping of a slice: cells along each left-out section direction of the box the slice is embedded in "
          "(odd; 0: project images onto the slice)");
    s.add("depth_span", &M::depth_span,
          "half-width of that box along each left-out direction (default: 1/8 of the model's plausible range)");
    s.add("method", &M::method, "direct | cell (simple cell mapping) | gcm (generalized cell mapping)");
    return s;
  }();
  return spec;
}

analysis::BasinGrid BasinGridSpec::resolve(const WalkerModel& model, const StateVector& base) const {
  const bool directions = !dir[0].empty() || !dir[1].empty() || !dir[2].empty();
  if (directions && !axes.empty()) throw OptionError("axes", joined(axes), "{axes} and {dir1}/{dir2}/{dir3} exclude each other");
  analysis::BasinGrid g;
  g.base = base;
  g.axes = directions ? direction_axes(dir, model) : coordinate_axes(axes, model);
  // Ranges: given, or (coordinate mode) the model's plausible box.
  const SectionBox box = model.plausible_section_box(0.0);
  for (int k = 0; k < 3; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (k >= g.dim()) {
      refuse_range_beyond_grid(k, g.dim(), range[ku], span[ku]);
      continue;
    }
    set_axis_range(g.axes[ku], k, range[ku], span[ku], directions, base, box);
  }
  set_cells(g, cells);
  g.validate(model);
  return g;
}

}  // namespace saunter::app
