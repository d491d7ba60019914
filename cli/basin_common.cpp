#include "basin_common.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "saunter/util/parse_number.hpp"

namespace saunter::cli {

namespace fs = std::filesystem;

void BasinGridArgs::add_to(CLI::App& app) {
  app.add_option("--init", init,
                 "base section state (the fixed coordinates, or the point the plane passes through): "
                 "default | a | b | v1,v2,...")
      ->capture_default_str();
  app.add_option("--axes", axes, "slice axes: 1-3 section coordinate names, comma-separated (default: the first two)");
  for (int k = 0; k < 3; ++k) {
    app.add_option("--dir" + std::to_string(k + 1), dir[k],
                   "direction mode: axis " + std::to_string(k + 1) + " along this section-state direction v1,v2,...");
    app.add_option("--range" + std::to_string(k + 1), range[k],
                   "axis " + std::to_string(k + 1) + " range LO HI (coordinate values; offsets in direction mode)")
        ->expected(2)
        ->allow_extra_args(false);
    app.add_option("--span" + std::to_string(k + 1), span[k],
                   "axis " + std::to_string(k + 1) + " range base -H .. base +H (offsets -H .. H in direction mode)");
  }
  app.add_option("--cells", cells, "cells per axis: N (all axes) or N1,N2[,N3]")->capture_default_str();
  app.add_option("--steps", steps, "steps walked per start at most")->capture_default_str();
  app.add_option("--convergence-tol", convergence_tol,
                 "converged: max-norm distance to a point of an attractor's orbit below this")
      ->capture_default_str();
  app.add_option("--max-period", max_period, "longest gait period detected by recurrence")->capture_default_str();
  app.add_option("--samples", samples, "gcm: sample points per axis and cell")->capture_default_str();
  app.add_option("--outside-steps", outside_steps, "cell mapping: steps an image outside the grid is followed")
      ->capture_default_str();
  app.add_option("--depth", depth,
                 "cell mapping of a slice: cells along each left-out section direction of the box the slice is "
                 "embedded in (odd; 0: project images onto the slice)")
      ->capture_default_str();
  app.add_option("--depth-span", depth_span,
                 "half-width of that box along each left-out direction (default: 1/8 of the model's plausible range)");
  app.add_option("--threads", threads, "worker threads (0: all cores)")->capture_default_str();
  app.add_option("--method", method, "direct | cell (simple cell mapping) | gcm (generalized cell mapping)")
      ->capture_default_str();
}

namespace {

std::string names_list(const WalkerModel& m) {
  std::string s;
  for (const auto& n : m.section_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (true) {
    const std::size_t e = text.find(',', b);
    out.push_back(text.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

}  // namespace

analysis::BasinGrid BasinGridArgs::grid(const WalkerModel& model, const StateVector& base) const {
  const int sd = model.section_dim();
  const auto names = model.section_names();
  const bool directions = !dir[0].empty() || !dir[1].empty() || !dir[2].empty();
  if (directions && !axes.empty()) throw std::invalid_argument("--axes and --dir1/--dir2/--dir3 exclude each other");
  analysis::BasinGrid g;
  g.base = base;
  if (directions) {
    int n = 0;
    while (n < 3 && !dir[n].empty()) ++n;
    for (int k = n; k < 3; ++k)
      if (!dir[k].empty()) throw std::invalid_argument("--dir" + std::to_string(k + 1) + ": given without --dir" + std::to_string(k));
    for (int k = 0; k < n; ++k) {
      const std::string flag = "--dir" + std::to_string(k + 1);
      const std::vector<double> v = parse_double_list(dir[k], flag);
      if (static_cast<int>(v.size()) != sd)
        throw std::invalid_argument(flag + ": model " + model.name() + " takes " + std::to_string(sd) + " values (" +
                                    names_list(model) + "), got " + std::to_string(v.size()));
      analysis::BasinAxis a;
      a.direction.resize(sd);
      for (int i = 0; i < sd; ++i) a.direction[i] = v[static_cast<std::size_t>(i)];
      if (a.direction.cwiseAbs().maxCoeff() == 0.0) throw std::invalid_argument(flag + ": the direction must not be zero");
      g.axes.push_back(a);
    }
  } else {
    std::vector<std::string> ax = axes.empty() ? std::vector<std::string>(names.begin(), names.begin() + std::min(2, sd))
                                               : split_names(axes);
    if (ax.size() > 3 || static_cast<int>(ax.size()) > sd)
      throw std::invalid_argument("--axes " + axes + ": at most " + std::to_string(std::min(3, sd)) +
                                  " section coordinates of model " + model.name() + " (" + names_list(model) + ")");
    for (const std::string& n : ax) {
      const auto it = std::find(names.begin(), names.end(), n);
      if (it == names.end())
        throw std::invalid_argument("--axes: '" + n + "' is not a section coordinate of model " + model.name() + " (" +
                                    names_list(model) + ")");
      analysis::BasinAxis a;
      a.coordinate = static_cast<int>(it - names.begin());
      for (const auto& b : g.axes)
        if (b.coordinate == a.coordinate) throw std::invalid_argument("--axes: '" + n + "' is given twice");
      g.axes.push_back(a);
    }
  }
  // Ranges: given, or (coordinate mode) the model's plausible box.
  const SectionBox box = model.plausible_section_box(0.0);
  for (int k = 0; k < 3; ++k) {
    const std::string flag = "--range" + std::to_string(k + 1);
    if (k >= g.dim()) {
      if (span[k]) throw std::invalid_argument("--span" + std::to_string(k + 1) + ": the grid has only " + std::to_string(g.dim()) + " axes");
      if (!range[k].empty()) throw std::invalid_argument(flag + ": the grid has only " + std::to_string(g.dim()) + " axes");
      continue;
    }
    analysis::BasinAxis& a = g.axes[static_cast<std::size_t>(k)];
    if (span[k]) {
      const std::string sflag = "--span" + std::to_string(k + 1);
      if (!range[k].empty()) throw std::invalid_argument(sflag + " and " + flag + " exclude each other");
      const double h = *span[k];
      if (!(std::isfinite(h) && h > 0.0)) throw std::invalid_argument(sflag + " " + std::to_string(h) + ": must be finite and > 0");
      const double c = directions ? 0.0 : base[a.coordinate];
      a.lo = c - h;
      a.hi = c + h;
    } else if (range[k].empty()) {
      if (directions) throw std::invalid_argument(flag + " LO HI (or --span" + std::to_string(k + 1) + " H) is required in direction mode");
      a.lo = box.lo[a.coordinate];
      a.hi = box.hi[a.coordinate];
    } else {
      a.lo = range[k][0];
      a.hi = range[k][1];
      if (!(std::isfinite(a.lo) && std::isfinite(a.hi)))
        throw std::invalid_argument(flag + ": bounds must be finite numbers");
      if (!(a.lo < a.hi))
        throw std::invalid_argument(flag + " " + std::to_string(a.lo) + " " + std::to_string(a.hi) +
                                    ": the range is empty; LO must be below HI");
    }
  }
  // Cells.
  const std::vector<std::string> cs = split_names(cells);
  if (cs.size() != 1 && static_cast<int>(cs.size()) != g.dim())
    throw std::invalid_argument("--cells " + cells + ": give one count or one per axis (" + std::to_string(g.dim()) + ")");
  for (int k = 0; k < g.dim(); ++k) {
    const std::string& t = cs[cs.size() == 1 ? 0 : static_cast<std::size_t>(k)];
    const double v = parse_double(t, "--cells");
    if (!(v >= 1.0 && v == std::floor(v) && v <= 1e8))
      throw std::invalid_argument("--cells " + cells + ": each count must be a whole number in [1, 100000000]");
    g.axes[static_cast<std::size_t>(k)].cells = static_cast<long>(v);
  }
  try {
    g.validate(model);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(basin_flag_names(e.what()));
  }
  return g;
}

analysis::BasinMethod BasinGridArgs::method_kind() const {
  try {
    return analysis::parse_basin_method(method);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--" + std::string(e.what()));
  }
}

analysis::FollowOptions BasinGridArgs::follow() const {
  analysis::FollowOptions f;
  f.max_steps = steps;
  f.convergence_tol = convergence_tol;
  f.max_period = max_period;
  try {
    f.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(basin_flag_names(e.what()));
  }
  return f;
}

std::string basin_flag_names(std::string msg) {
  static const std::pair<const char*, const char*> fields[] = {
      {"max_steps = ", "--steps "},          {"convergence_tol = ", "--convergence-tol "},
      {"max_period = ", "--max-period "},    {"samples = ", "--samples "},
      {"outside_steps = ", "--outside-steps "}, {"threads = ", "--threads "},
      {"depth = ", "--depth "},              {"depth_span = ", "--depth-span "},
      {"slope_min = ", "--slope-min "},      {"slope_max = ", "--slope-max "},
      {"slope_count = ", "--slopes "},       {"branch_tol = ", "--branch-tol "},
      {"slope = ", "--slope "}};
  for (const auto& [field, flag] : fields)
    if (msg.rfind(field, 0) == 0) return std::string(flag) + msg.substr(std::string(field).size());
  static const std::pair<const char*, const char*> prefixes[] = {
      {"axis 1 range", "--range1"}, {"axis 2 range", "--range2"}, {"axis 3 range", "--range3"},
      {"axis 1 cells", "--cells"},  {"axis 2 cells", "--cells"},  {"axis 3 cells", "--cells"},
      {"axis 1 direction", "--dir1"}, {"axis 2 direction", "--dir2"}, {"axis 3 direction", "--dir3"},
      {"axis 1", "--axes"},         {"axis 2", "--axes"},         {"axis 3", "--axes"},
      {"axes", "--axes"},           {"cells", "--cells"},         {"base", "--init"}};
  for (const auto& [field, flag] : prefixes)
    if (msg.rfind(field, 0) == 0) return std::string(flag) + msg.substr(std::string(field).size());
  return msg;
}

void check_output_file(const std::string& flag, const std::string& path) {
  if (path.empty()) throw std::invalid_argument(flag + ": must name a file");
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw std::invalid_argument(flag + " " + path + ": directory " + dir.string() + " does not exist");
  if (fs::is_directory(path, ec)) throw std::invalid_argument(flag + " " + path + ": is a directory");
}

std::string sibling_path(const std::string& path, const std::string& suffix) {
  fs::path p(path);
  fs::path s = p.parent_path() / p.stem();
  s += suffix;
  return s.string();
}

}  // namespace saunter::cli
