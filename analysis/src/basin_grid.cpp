#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/analysis/basin_grid.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Dense>

namespace saunter::analysis {

namespace {

constexpr long kMaxCells = 100'000'000;

}  // namespace

long BasinGrid::cell_count() const {
  long n = axes.empty() ? 0 : 1;
  for (const auto& a : axes) n *= a.cells;
  return n;
}

long BasinGrid::row_count() const { return axes.empty() ? 0 : cell_count() / axes[0].cells; }

long BasinGrid::cell(const long* idx) const {
  long c = 0;
  for (int k = dim() - 1; k >= 0; --k) c = c * axes[static_cast<std::size_t>(k)].cells + idx[k];
  return c;
}

void BasinGrid::index(long c, long* idx) const {
  for (int k = 0; k < dim(); ++k) {
    const long n = axes[static_cast<std::size_t>(k)].cells;
    idx[k] = c % n;
    c /= n;
  }
}

double BasinGrid::centre(int k, long i) const {
  const BasinAxis& a = axes[static_cast<std::size_t>(k)];
  return a.lo + (a.hi - a.lo) * (static_cast<double>(i) + 0.5) / static_cast<double>(a.cells);
}

StateVector BasinGrid::point(const double* t) const {
  StateVector s = base;
  if (direction_mode()) {
    for (int k = 0; k < dim(); ++k) s += t[k] * axes[static_cast<std::size_t>(k)].direction;
  } else {
    for (int k = 0; k < dim(); ++k) s[axes[static_cast<std::size_t>(k)].coordinate] = t[k];
  }
  return s;
}

StateVector BasinGrid::centre_point(long c) const {
  long idx[3] = {0, 0, 0};
  double t[3] = {0, 0, 0};
  index(c, idx);
  for (int k = 0; k < dim(); ++k) t[k] = centre(k, idx[k]);
  return point(t);
}

void BasinGrid::coordinates(const StateVector& s, double* t) const {
  if (!direction_mode()) {
    for (int k = 0; k < dim(); ++k) t[k] = s[axes[static_cast<std::size_t>(k)].coordinate];
    return;
  }
  const Eigen::Index n = base.size();
  Eigen::MatrixXd D(n, dim());
  for (int k = 0; k < dim(); ++k) D.col(k) = Eigen::VectorXd(axes[static_cast<std::size_t>(k)].direction);
  const Eigen::VectorXd x = D.colPivHouseholderQr().solve(Eigen::VectorXd(s - base));
  for (int k = 0; k < dim(); ++k) t[k] = x[k];
}

std::optional<long> BasinGrid::locate(const StateVector& s) const {
  if (!s.allFinite()) return std::nullopt;
  double t[3] = {0, 0, 0};
  coordinates(s, t);
  long idx[3] = {0, 0, 0};
  for (int k = 0; k < dim(); ++k) {
    const BasinAxis& a = axes[static_cast<std::size_t>(k)];
    const double u = (t[k] - a.lo) / (a.hi - a.lo) * static_cast<double>(a.cells);
    if (!(u >= 0.0 && u < static_cast<double>(a.cells))) return std::nullopt;
    idx[k] = static_cast<long>(u);
  }
  return cell(idx);
}

std::vector<std::string> BasinGrid::axis_names(const WalkerModel& model) const {
  std::vector<std::string> names;
  const auto sn = model.section_names();
  for (int k = 0; k < dim(); ++k) {
    const BasinAxis& a = axes[static_cast<std::size_t>(k)];
    std::string n(1, 'u');
    n += std::to_string(k + 1);  // (not "u" + ...: a GCC 12 -Wrestrict false positive)
    names.push_back(direction_mode() ? n : sn[static_cast<std::size_t>(a.coordinate)]);
  }
  return names;
}

void BasinGrid::validate(const WalkerModel& model) const {
  const int sd = model.section_dim();
  if (axes.empty() || dim() > 3 || dim() > sd)
    throw OptionError("axes", "", std::to_string(dim()) + " given; a basin grid has 1 to " +
                                      std::to_string(std::min(3, sd)) + " axes for model " + model.name() +
                                      " (its section has " + std::to_string(sd) + " coordinates)");
  if (base.size() != sd)
    throw OptionError("base", "", "model " + model.name() + " takes " + std::to_string(sd) + " values, got " +
                                      std::to_string(base.size()));
  if (!base.allFinite()) throw OptionError("base", "", "section state values must be finite");
  const bool dir = direction_mode();
  for (int k = 0; k < dim(); ++k) {
    const BasinAxis& a = axes[static_cast<std::size_t>(k)];
    const std::string ax = "axis " + std::to_string(k + 1), n = std::to_string(k + 1);
    if ((a.coordinate < 0) != dir) throw OptionError("axes", "", "axes are either all section coordinates or all directions");
    if (!dir) {
      if (a.coordinate >= sd)
        throw OptionError("axes", "", ax + ": coordinate index " + std::to_string(a.coordinate) +
                                          " is not a section coordinate of model " + model.name());
      for (int j = 0; j < k; ++j)
        if (axes[static_cast<std::size_t>(j)].coordinate == a.coordinate)
          throw OptionError("axes", "", ax + ": coordinate " +
                                            model.section_names()[static_cast<std::size_t>(a.coordinate)] + " is used twice");
    } else {
      if (a.direction.size() != sd)
        throw OptionError("dir" + n, "", "model " + model.name() + " takes " + std::to_string(sd) + " values, got " +
                                             std::to_string(a.direction.size()));
      if (!a.direction.allFinite() || a.direction.cwiseAbs().maxCoeff() == 0.0)
        throw OptionError("dir" + n, "", "must be finite and not zero");
    }
    if (!(std::isfinite(a.lo) && std::isfinite(a.hi)))
      throw OptionError("range" + n, format_g(a.lo) + " " + format_g(a.hi), "bounds must be finite");
    if (!(a.lo < a.hi))
      throw OptionError("range" + n, format_g(a.lo) + " " + format_g(a.hi), "the range is empty; LO must be below HI");
    if (a.cells < 1 || a.cells > kMaxCells)
      throw OptionError("cells", std::to_string(a.cells), ax + ": must be in [1, " + std::to_string(kMaxCells) + "]");
  }
  double total = 1.0;
  for (const auto& a : axes) total *= static_cast<double>(a.cells);
  if (total > static_cast<double>(kMaxCells))
    throw OptionError("cells", "", format_g(total) + " cells in all; at most " + std::to_string(kMaxCells));
  if (dir) {
    Eigen::MatrixXd D(sd, dim());
    for (int k = 0; k < dim(); ++k) D.col(k) = Eigen::VectorXd(axes[static_cast<std::size_t>(k)].direction).normalized();
    if (Eigen::FullPivLU<Eigen::MatrixXd>(D).rank() < dim())
      throw OptionError("axes", "", "the directions must be linearly independent");
  }
}

nlohmann::json BasinGrid::to_json(const WalkerModel& model) const {
  nlohmann::json j;
  j["mode"] = direction_mode() ? "directions" : "coordinates";
  j["base"] = std::vector<double>(base.data(), base.data() + base.size());
  j["section_names"] = model.section_names();
  const auto names = axis_names(model);
  nlohmann::json ja = nlohmann::json::array();
  for (int k = 0; k < dim(); ++k) {
    const BasinAxis& a = axes[static_cast<std::size_t>(k)];
    nlohmann::json x;
    x["name"] = names[static_cast<std::size_t>(k)];
    if (direction_mode())
      x["direction"] = std::vector<double>(a.direction.data(), a.direction.data() + a.direction.size());
    else
      x["coordinate"] = a.coordinate;
    x["lo"] = a.lo;
    x["hi"] = a.hi;
    x["cells"] = a.cells;
    ja.push_back(x);
  }
  j["axes"] = ja;
  return j;
}

}  // namespace saunter::analysis
