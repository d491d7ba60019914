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

}  // namespace

analysis::BasinMethod BasinMethodSettings::method_kind() const { return analysis::parse_basin_method(method); }

analysis::BasinGrid BasinGridSpec::resolve(const WalkerModel& model, const StateVector& base) const {
  const int sd = model.section_dim();
  const auto names = model.section_names();
  const bool directions = !dir[0].empty() || !dir[1].empty() || !dir[2].empty();
  if (directions && !axes.empty()) throw OptionError("axes", joined(axes), "{axes} and {dir1}/{dir2}/{dir3} exclude each other");
  analysis::BasinGrid g;
  g.base = base;
  if (directions) {
    int n = 0;
    while (n < 3 && !dir[static_cast<std::size_t>(n)].empty()) ++n;
    for (int k = n; k < 3; ++k)
      if (!dir[static_cast<std::size_t>(k)].empty())
        throw OptionError("dir" + std::to_string(k + 1), "", "given without {dir" + std::to_string(k) + "}");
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
      g.axes.push_back(a);
    }
  } else {
    const std::vector<std::string> ax =
        axes.empty() ? std::vector<std::string>(names.begin(), names.begin() + std::min(2, sd)) : axes;
    if (ax.size() > 3 || static_cast<int>(ax.size()) > sd)
      throw OptionError("axes", joined(axes), "at most " + std::to_string(std::min(3, sd)) +
                                                  " section coordinates of model " + model.name() + " (" +
                                                  names_list(model) + ")");
    for (const std::string& n : ax) {
      const auto it = std::find(names.begin(), names.end(), n);
      if (it == names.end())
        throw OptionError("axes", "", "'" + n + "' is not a section coordinate of model " + model.name() + " (" +
                                          names_list(model) + ")");
      analysis::BasinAxis a;
      a.coordinate = static_cast<int>(it - names.begin());
      for (const auto& b : g.axes)
        if (b.coordinate == a.coordinate) throw OptionError("axes", "", "'" + n + "' is given twice");
      g.axes.push_back(a);
    }
  }
  // Ranges: given, or (coordinate mode) the model's plausible box.
  const SectionBox box = model.plausible_section_box(0.0);
  for (int k = 0; k < 3; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const std::string rfield = "range" + std::to_string(k + 1), sfield = "span" + std::to_string(k + 1);
    if (k >= g.dim()) {
      if (span[ku]) throw OptionError(sfield, "", "the grid has only " + std::to_string(g.dim()) + " axes");
      if (range[ku]) throw OptionError(rfield, "", "the grid has only " + std::to_string(g.dim()) + " axes");
      continue;
    }
    analysis::BasinAxis& a = g.axes[ku];
    if (span[ku]) {
      if (range[ku]) throw OptionError(sfield, "", "{" + sfield + "} and {" + rfield + "} exclude each other");
      const double h = *span[ku];
      if (!(std::isfinite(h) && h > 0.0)) throw OptionError(sfield, format_g(h), "must be finite and > 0");
      const double c = directions ? 0.0 : base[a.coordinate];
      a.lo = c - h;
      a.hi = c + h;
    } else if (!range[ku]) {
      if (directions)
        throw OptionError(rfield, "", "LO HI (or {" + sfield + "} H) is required in direction mode");
      a.lo = box.lo[a.coordinate];
      a.hi = box.hi[a.coordinate];
    } else {
      a.lo = range[ku]->first;
      a.hi = range[ku]->second;
      if (!(std::isfinite(a.lo) && std::isfinite(a.hi))) throw OptionError(rfield, "", "bounds must be finite numbers");
      if (!(a.lo < a.hi))
        throw OptionError(rfield, format_g(a.lo) + " " + format_g(a.hi), "the range is empty; LO must be below HI");
    }
  }
  if (cells.size() != 1 && static_cast<int>(cells.size()) != g.dim())
    throw OptionError("cells", joined(cells), "give one count or one per axis (" + std::to_string(g.dim()) + ")");
  for (int k = 0; k < g.dim(); ++k) {
    const long v = cells[cells.size() == 1 ? 0 : static_cast<std::size_t>(k)];
    if (v < 1 || v > 100'000'000)
      throw OptionError("cells", joined(cells), "each count must be a whole number in [1, 100000000]");
    g.axes[static_cast<std::size_t>(k)].cells = v;
  }
  g.validate(model);
  return g;
}

}  // namespace saunter::app
