#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/analysis/basin_sweep.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <numbers>
#include <stdexcept>

#include "saunter/control/controller.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/section_bytes.hpp"
#include "detail/item_codec.hpp"

namespace saunter::analysis {

namespace fs = std::filesystem;

namespace {


// Max-norm distance between two orbits of one period: the farthest point of either from the other.
double orbit_distance(const Attractor& a, const Attractor& b) {
  double d = 0.0;
  for (const auto& p : a.orbit) d = std::max(d, distance_to_orbit(p, b));
  for (const auto& p : b.orbit) d = std::max(d, distance_to_orbit(p, a));
  return d;
}

}  // namespace

std::string to_string(BasinMethod m) {
  switch (m) {
    case BasinMethod::direct: return "direct";
    case BasinMethod::cell: return "cell";
    case BasinMethod::gcm: return "gcm";
  }
  return "unknown";
}

BasinMethod parse_basin_method(const std::string& s) {
  for (BasinMethod m : {BasinMethod::direct, BasinMethod::cell, BasinMethod::gcm})
    if (to_string(m) == s) return m;
  throw OptionError("method", s,
                    "must be direct (simulate every cell), cell (simple cell mapping) or gcm (generalized cell mapping)");
}

void BasinSweepOptions::validate(const WalkerModel& model) const {
  require_valid_slope("slope_min", slope_min);
  require_valid_slope("slope_max", slope_max);
  if (slope_max < slope_min)
    throw OptionError("slope_max", format_g(slope_max),
                      "is below {slope_min} = " + format_g(slope_min) + "; the slope range must not be inverted");
  if (slope_count < 1 || slope_count > 100'000)
    throw OptionError("slope_count", std::to_string(slope_count), "must be in [1, 100000]");
  if (slope_max == slope_min && slope_count != 1)
    throw OptionError("slope_count", std::to_string(slope_count), "must be 1 when {slope_min} == {slope_max}");
  if (!(std::isfinite(branch_tol) && branch_tol > 0.0))
    throw OptionError("branch_tol", format_g(branch_tol), "must be finite and > 0");
  cell_mapping(0).validate(model);
}

CellMappingOptions BasinSweepOptions::cell_mapping(long i) const {
  CellMappingOptions c;
  c.grid = grid;
  c.slope = slope(i);
  c.method = method == BasinMethod::gcm ? CellMappingMethod::generalized : CellMappingMethod::simple;
  c.samples = samples;
  c.outside_steps = outside_steps;
  c.depth = depth;
  c.depth_span = depth_span;
  c.follow = follow;
  c.threads = threads;
  return c;
}

long BasinSweepOptions::cells_per_map(const WalkerModel& model) const {
  return method == BasinMethod::direct ? grid.cell_count() : cell_mapping_grid(model, cell_mapping(0)).cell_count();
}

double BasinSweepOptions::slope(long i) const {
  if (slope_count <= 1) return slope_min;
  if (i >= slope_count - 1) return slope_max;
  return slope_min + (slope_max - slope_min) * static_cast<double>(i) / static_cast<double>(slope_count - 1);
}

SlopeBasins slope_basins(long index, const BasinMap& m) {
  const BasinCounts c = count_outcomes(m);
  SlopeBasins s;
  s.index = index;
  s.slope = m.slope;
  s.total = c.total;
  s.walking = c.walking;
  s.fell = c.fell;
  s.invalid = c.invalid;
  s.outside = c.outside;
  for (const Attractor& a : m.attractors)
    s.attractors.push_back({a, c.per_attractor[static_cast<std::size_t>(a.id - 1)], 0});
  return s;
}

std::vector<SlopeBasins> basin_sweep(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                                     const BasinSweepOptions& opt, std::vector<SlopeBasins> previous,
                                     const BasinSweepHooks& hooks) {
  opt.validate(*model);
  std::map<long, SlopeBasins> done;
  for (auto& s : previous) done[s.index] = std::move(s);
  std::vector<long> todo;
  for (long i = 0; i < opt.slope_count; ++i)
    if (!done.count(i)) todo.push_back(i);
  const long n = static_cast<long>(todo.size());
  const ParallelOptions popt{opt.threads, hooks.stop};
  // A map does not depend on its thread count, so neither does the sweep.
  const int map_threads = inner_threads(popt, n);
  std::mutex mu;
  auto cells_done = [&](long c) {
    if (!hooks.on_cells) return;
    const std::lock_guard<std::mutex> lock(mu);
    hooks.on_cells(c);
  };
  // The map of slope i, or nothing if it was stopped part way (a stopped slope is dropped).
  auto one = [&](long i, const std::atomic<bool>* stop) -> std::optional<SlopeBasins> {
    BasinMap m;
    if (opt.method == BasinMethod::direct) {
      DirectBasinOptions d;
      d.grid = opt.grid;
      d.slope = opt.slope(i);
      d.follow = opt.follow;
      d.threads = map_threads;
      BasinHooks h;
      h.stop = stop;
      if (hooks.on_cells) h.on_row_done = [&](long, const std::vector<CellOutcome>& c) { cells_done(static_cast<long>(c.size())); };
      m = direct_basin_map(model, integrator, ctl, d, {}, h);
    } else {
      CellMappingOptions c = opt.cell_mapping(i);
      c.threads = map_threads;
      if (c.depth > 0 && c.grid.dim() < model->section_dim()) c.hold = slice_attractor_points(model, integrator, ctl, c);
      CellMappingHooks h;
      h.stop = stop;
      h.on_cells_mapped = cells_done;
      m = cell_mapping_basin_map(model, integrator, ctl, c, h);
    }
    if (!m.complete()) return std::nullopt;
    return slope_basins(i, m);
  };
  auto commit = [&](SlopeBasins&& s) {
    const std::lock_guard<std::mutex> lock(mu);
    if (hooks.on_slope_done) hooks.on_slope_done(s);
    done[s.index] = std::move(s);
  };
  // Only the gatherer knows which slopes a checkpoint holds, so a slope travels as its grid index.
  RemoteItems remote;
  remote.task = id_task("BSTK", [&](long i) { return todo[static_cast<std::size_t>(i)]; });
  remote.run = [&](const std::string& task, int) {
    const long i = read_id_task(task, "BSTK", opt.slope_count, "slope");
    std::optional<SlopeBasins> s = one(i, nullptr);  // another process runs its slope to the end
    if (!s) throw std::logic_error("basin_sweep: a map without a stop flag did not finish");
    SectionWriter res("BSRS");
    detail::put(res, *s);
    return section_bytes(res);
  };
  remote.accept = [&](long i, const std::string& result) {
    SectionReader res = read_section_bytes(result, "BSRS");
    SlopeBasins s = detail::get_slope_basins(res);
    res.finish();
    if (s.index != todo[static_cast<std::size_t>(i)]) res.corrupt("the result of another slope");
    cells_done(s.total);
    commit(std::move(s));
  };
  distributed_for(n, popt, hooks.distributor, [&](long i, int) {
    if (std::optional<SlopeBasins> s = one(todo[static_cast<std::size_t>(i)], hooks.stop)) commit(std::move(*s));
  }, remote);
  std::vector<SlopeBasins> out;
  for (auto& [i, s] : done) out.push_back(std::move(s));
  // Branches are joined where the outputs are written (the gatherer, which alone has every slope).
  if (static_cast<long>(out.size()) == opt.slope_count) {
    StepMap map(model, integrator);
    const std::unique_ptr<Controller> c = ctl.clone();
    const OrbitContinuation newton = [&](const Attractor& a, double, double to) -> std::optional<Attractor> {
      NewtonOptions no = opt.follow.newton;
      no.period = a.period;
      const FixedPoint fp = find_fixed_point(map, a.orbit[0], to, *c, no);
      if (!fp.converged()) return std::nullopt;
      return attractor_from_fixed_point(fp);
    };
    join_branches(out, opt.branch_tol, newton);
  }
  return out;
}

void join_branches(std::vector<SlopeBasins>& slopes, double tol, const OrbitContinuation& continuation) {
  int next = 1;
  const SlopeBasins* prev = nullptr;
  for (SlopeBasins& s : slopes) {
    std::vector<char> taken(prev ? prev->attractors.size() : 0, 0);
    // The previous slope's attractors continued to this slope (Newton), matched first.
    std::vector<std::optional<Attractor>> cont(taken.size());
    if (prev && continuation)
      for (std::size_t j = 0; j < taken.size(); ++j)
        cont[j] = continuation(prev->attractors[j].attractor, prev->slope, s.slope);
    for (SweepAttractor& a : s.attractors) {
      a.branch = 0;
      for (std::size_t j = 0; j < taken.size() && !a.branch; ++j)
        if (!taken[j] && cont[j] && same_attractor(*cont[j], a.attractor, 1e-6)) {
          taken[j] = 1;
          a.branch = prev->attractors[j].branch;
        }
      if (prev && !a.branch) {
        double best = tol;
        std::size_t bi = taken.size();
        for (std::size_t j = 0; j < prev->attractors.size(); ++j) {
          const Attractor& b = prev->attractors[j].attractor;
          if (taken[j] || b.period != a.attractor.period) continue;
          const double d = orbit_distance(a.attractor, b);
          if (d <= best) best = d, bi = j;
        }
        if (bi < taken.size()) {
          taken[bi] = 1;
          a.branch = prev->attractors[bi].branch;
        }
      }
      if (a.branch == 0) a.branch = next++;
    }
    prev = &s;
  }
}

// ---- CSV ----------------------------------------------------------------------------------

nlohmann::json basin_sweep_parameters(const WalkerModel& model, const Controller& ctl,
                                      const IntegratorOptions& integrator, const BasinSweepOptions& opt) {
  nlohmann::json j = run_identity(model, ctl, integrator);
  j["method"] = to_string(opt.method);
  j["slope_min"] = opt.slope_min;
  j["slope_max"] = opt.slope_max;
  j["slope_count"] = opt.slope_count;
  j["grid"] = opt.grid.to_json(model);
  j["follow"] = follow_options_json(opt.follow);
  j["samples_per_axis"] = opt.method == BasinMethod::gcm ? nlohmann::json(opt.samples) : nlohmann::json(1);
  j["outside_steps"] = opt.method == BasinMethod::direct ? nlohmann::json(nullptr) : nlohmann::json(opt.outside_steps);
  if (opt.method != BasinMethod::direct) {
    const BasinGrid g = cell_mapping_grid(model, opt.cell_mapping(0));
    j["mapped_grid"] = g.dim() > opt.grid.dim() ? g.to_json(model) : nlohmann::json(nullptr);
  }
  return j;
}

// ---- checkpoint ---------------------------------------------------------------------------

namespace {

// Rows: index, slope, kind, attractor, period, point, <section>, step_period, gait_period,
// spectral_radius, cells. Kinds: "orbit" (one per orbit point; cells on point 0), "counts" (the
// other outcomes in the section columns: walking, fell, invalid, outside, total ...), "end".
std::vector<std::string> partial_header(const WalkerModel& model) {
  std::vector<std::string> h{"index", "slope", "kind", "attractor", "period", "point"};
  for (const auto& n : model.section_names()) h.push_back(n);
  for (const char* n : {"step_period", "gait_period", "spectral_radius", "cells", "walking", "fell", "invalid",
                        "outside", "total"})
    h.emplace_back(n);
  return h;
}

PartialRows slope_rows(const SlopeBasins& s, int dim) {
  PartialRows rows;
  auto base = [&](const char* kind) {
    return std::vector<std::string>{std::to_string(s.index), format_partial_double(s.slope), kind};
  };
  for (const SweepAttractor& a : s.attractors)
    for (std::size_t p = 0; p < a.attractor.orbit.size(); ++p) {
      auto f = base("orbit");
      f.push_back(std::to_string(a.attractor.id));
      f.push_back(std::to_string(a.attractor.period));
      f.push_back(std::to_string(p));
      for (int i = 0; i < dim; ++i) f.push_back(format_partial_double(a.attractor.orbit[p][i]));
      f.push_back(format_partial_double(p < a.attractor.step_periods.size() ? a.attractor.step_periods[p] : NAN));
      f.push_back(format_partial_double(a.attractor.gait_period));
      f.push_back(format_partial_double(a.attractor.spectral_radius));
      f.push_back(std::to_string(a.cells));
      for (int k = 0; k < 5; ++k) f.emplace_back("0");
      rows.push_back(std::move(f));
    }
  auto f = base("end");
  for (int k = 0; k < 3 + dim + 4; ++k) f.emplace_back(k < 3 ? "0" : "");
  f[f.size() - 1] = std::to_string(s.attractors.size());  // cells column holds the attractor count
  for (long v : {s.walking, s.fell, s.invalid, s.outside, s.total}) f.push_back(std::to_string(v));
  rows.push_back(std::move(f));
  return rows;
}

}  // namespace

std::vector<PartialStream> BasinSweepCheckpoint::streams(const WalkerModel& model) { return {{"", partial_header(model)}}; }

bool BasinSweepCheckpoint::exists(const fs::path& out, const WalkerModel& model) {
  return PartialResults::exists(out, streams(model));
}

void BasinSweepCheckpoint::remove(const fs::path& out, const WalkerModel& model) {
  PartialResults::remove(out, streams(model));
}

std::vector<SlopeBasins> BasinSweepCheckpoint::load(const fs::path& out, const WalkerModel& model,
                                                    const BasinSweepOptions& opt, const nlohmann::json& parameters) {
  const auto st = streams(model);
  const PartialRows rows = PartialResults::load(out, st, parameters)[0];
  const fs::path p = PartialResults::path(out);
  const int dim = model.section_dim();
  std::map<long, SlopeBasins> slopes;
  std::map<long, std::map<int, SweepAttractor>> atts;
  std::map<long, std::map<int, int>> points;
  std::vector<long> complete;
  for (const auto& f : rows) {
    const long index = parse_partial_long(f[0], p);
    if (index < 0 || index >= opt.slope_count || opt.slope(index) != parse_partial_double(f[1], p))
      throw std::invalid_argument("checkpoint file " + p.string() + ": slope " + f[1] + " is not on this run's grid");
    std::size_t k = 6 + static_cast<std::size_t>(dim);
    if (f[2] == "orbit") {
      const int id = static_cast<int>(parse_partial_long(f[3], p));
      SweepAttractor& a = atts[index][id];
      a.attractor.id = id;
      a.attractor.period = static_cast<int>(parse_partial_long(f[4], p));
      const long pt = parse_partial_long(f[5], p);
      if (a.attractor.period < 1 || pt < 0 || pt >= a.attractor.period)
        throw std::invalid_argument("checkpoint file " + p.string() + ": bad orbit point");
      a.attractor.orbit.resize(static_cast<std::size_t>(a.attractor.period), StateVector::Zero(dim));
      a.attractor.step_periods.resize(static_cast<std::size_t>(a.attractor.period), NAN);
      for (int i = 0; i < dim; ++i) a.attractor.orbit[static_cast<std::size_t>(pt)][i] = parse_partial_double(f[6 + static_cast<std::size_t>(i)], p);
      a.attractor.step_periods[static_cast<std::size_t>(pt)] = parse_partial_double(f[k], p);
      a.attractor.gait_period = parse_partial_double(f[k + 1], p);
      a.attractor.spectral_radius = parse_partial_double(f[k + 2], p);
      a.cells = parse_partial_long(f[k + 3], p);
      ++points[index][id];
    } else if (f[2] == "end") {
      SlopeBasins& s = slopes[index];
      s.index = index;
      s.slope = opt.slope(index);
      const long natt = parse_partial_long(f[k + 3], p);
      s.walking = parse_partial_long(f[k + 4], p);
      s.fell = parse_partial_long(f[k + 5], p);
      s.invalid = parse_partial_long(f[k + 6], p);
      s.outside = parse_partial_long(f[k + 7], p);
      s.total = parse_partial_long(f[k + 8], p);
      s.attractors.resize(static_cast<std::size_t>(std::max(0L, natt)));
      complete.push_back(index);
    }
  }
  std::vector<SlopeBasins> result;
  for (long index : complete) {
    SlopeBasins& s = slopes[index];
    bool ok = true;
    for (std::size_t j = 0; j < s.attractors.size() && ok; ++j) {
      const int id = static_cast<int>(j) + 1;
      auto it = atts[index].find(id);
      ok = it != atts[index].end() && points[index][id] == it->second.attractor.period;
      if (ok) s.attractors[j] = it->second;
    }
    if (ok) result.push_back(std::move(s));
  }
  return result;
}

BasinSweepCheckpoint::BasinSweepCheckpoint(const fs::path& out, const WalkerModel& model, const nlohmann::json& meta,
                                           const std::vector<SlopeBasins>& finished)
    : dim_(model.section_dim()), files_(out, streams(model), meta, [&] {
        std::vector<PartialRows> init(1);
        for (const auto& s : finished)
          for (auto& r : slope_rows(s, model.section_dim())) init[0].push_back(std::move(r));
        return init;
      }()) {}

void BasinSweepCheckpoint::append(const SlopeBasins& s) { files_.append(0, slope_rows(s, dim_)); }

}  // namespace saunter::analysis
