#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/analysis/cell_mapping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include <Eigen/QR>

#include "detail/sparse_graph.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/parallel.hpp"
#include "saunter/util/section_bytes.hpp"

namespace saunter::analysis {

namespace {

// Where one sample point goes: a cell or a sink, in how many steps, and why it fell.
struct Image {
  long node = 0;
  int steps = 0;
  FallReason reason = FallReason::none;
};

// The outcome every cell of a periodic/persistent group shares.
struct GroupOutcome {
  CellOutcome o;  // label, attractor (provisional id), steps_to_fall for a group that falls
};

bool near_group(const BasinGrid& grid, const std::vector<long>& nodes, long cells, const StateVector& q) {
  const auto c = grid.locate(q);
  if (!c) return false;
  long qi[3] = {0, 0, 0};
  grid.index(*c, qi);
  for (long n : nodes) {
    if (n >= cells) continue;
    long ni[3] = {0, 0, 0};
    grid.index(n, ni);
    bool close = true;
    for (int k = 0; k < grid.dim() && close; ++k) close = std::abs(ni[k] - qi[k]) <= 1;
    if (close) return true;
  }
  return false;
}

GroupOutcome identify_group(CellFollower& f, AttractorRegistry& reg, const BasinGrid& grid, const std::vector<long>& nodes,
                            long cells, const FollowOptions& fo) {
  const std::size_t m = std::min<std::size_t>(8, nodes.size());
  GroupOutcome first;
  for (std::size_t k = 0; k < m; ++k) {
    const long cand = nodes[k * nodes.size() / m];
    const CellOutcome o = f.follow(grid.centre_point(cand));
    if (k == 0) first.o = o;
    if (o.label == CellLabel::converged) {
      GroupOutcome g;
      g.o.label = CellLabel::converged;
      g.o.attractor = o.attractor;
      return g;
    }
  }
  // No walk from the group converged: the group may still be a coarse image of an attractor whose
  // basin is thinner than a cell (Newton finds it from nearby).
  const StateVector s = grid.centre_point(nodes[0]);
  for (int p = 1; p <= fo.max_period; ++p) {
    const int id = f.polish(s, p);
    if (!id) continue;
    for (const Attractor& a : reg.snapshot())
      if (a.id == id)
        for (const StateVector& q : a.orbit)
          if (near_group(grid, nodes, cells, q)) {
            GroupOutcome g;
            g.o.label = CellLabel::converged;
            g.o.attractor = id;
            return g;
          }
  }
  first.o.steps_to_converge = -1;
  if (first.o.label != CellLabel::fell) first.o.steps_to_fall = -1;
  if (first.o.label == CellLabel::invalid) first.o.label = CellLabel::walking;  // cannot happen: group cells are valid
  return first;
}

}  // namespace

std::string to_string(CellMappingMethod m) { return m == CellMappingMethod::simple ? "cell" : "gcm"; }

void CellMappingOptions::validate(const WalkerModel& model) const {
  if (!(std::isfinite(slope) && std::abs(slope) < std::numbers::pi / 2))
    throw OptionError("slope", format_g(slope), "must be finite with |slope| < pi/2 rad");
  grid.validate(model);
  if (samples < 1 || samples > 16)
    throw OptionError("samples", std::to_string(samples), "must be in [1, 16]");
  if (outside_steps < 0 || outside_steps > 10'000)
    throw OptionError("outside_steps", std::to_string(outside_steps), "must be in [0, 10000]");
  if (depth < 0 || depth > 99 || (depth > 0 && depth % 2 == 0))
    throw OptionError("depth", std::to_string(depth),
                      "must be odd in [1, 99] (the slice is the middle layer), or 0 (no embedding)");
  if (depth_span && !(std::isfinite(*depth_span) && *depth_span > 0.0))
    throw OptionError("depth_span", format_g(*depth_span), "must be finite and > 0");
  if (depth > 0 && model.section_dim() > 3)
    throw OptionError("depth", std::to_string(depth), "embedding needs a section of at most 3 coordinates");
  follow.validate();
  if (threads < 0 || threads > 4096) throw OptionError("threads", std::to_string(threads), "must be in [0, 4096]");
}

namespace {

// Half-width and cell count of an added axis of half-width h and `cells` cells, widened at the
// same cell width (the count kept odd, so that the slice stays the middle layer, and at most 99)
// until every offset lies inside, half a cell from the edge.
std::pair<double, int> widened(double h, int cells, const std::vector<double>& offsets) {
  double need = 0.0;
  const double width = 2.0 * h / cells;
  for (double t : offsets) need = std::max(need, std::abs(t) + 0.5 * width);
  if (need <= h) return {h, cells};
  int n = static_cast<int>(std::ceil(2.0 * need / width));
  if (n % 2 == 0) ++n;
  if (n > 99) return {need, 99};  // coarser cells rather than a box that misses the attractor
  return {0.5 * n * width, n};
}

}  // namespace

std::vector<StateVector> slice_attractor_points(const ModelPtr& model, const IntegratorOptions& integrator,
                                                const Controller& ctl, const CellMappingOptions& opt, int per_axis) {
  opt.validate(*model);
  const BasinGrid& g = opt.grid;
  AttractorRegistry registry(opt.follow.match_tol());
  CellFollower follower(model, integrator, ctl, opt.slope, opt.follow, registry);
  follower.restart(registry);
  long idx[3] = {0, 0, 0}, count[3] = {1, 1, 1};
  for (int k = 0; k < g.dim(); ++k) count[k] = std::min<long>(per_axis, g.axes[static_cast<std::size_t>(k)].cells);
  for (idx[2] = 0; idx[2] < count[2]; ++idx[2])
    for (idx[1] = 0; idx[1] < count[1]; ++idx[1])
      for (idx[0] = 0; idx[0] < count[0]; ++idx[0]) {
        long cell[3] = {0, 0, 0};
        double t[3] = {0, 0, 0};
        for (int k = 0; k < g.dim(); ++k) {
          const long n = g.axes[static_cast<std::size_t>(k)].cells;
          // Evenly spread over the axis, the middle of each of count[k] stretches.
          cell[k] = std::min(n - 1, (2 * idx[k] + 1) * n / (2 * count[k]));
          t[k] = g.centre(k, cell[k]);
        }
        const StateVector s0 = g.point(t);
        if (model->invalid_start(s0, opt.slope)) continue;
        follower.follow(s0);
      }
  std::vector<StateVector> points;
  for (const Attractor& a : registry.snapshot())
    for (const StateVector& p : a.orbit) points.push_back(p);
  return points;
}

std::vector<StateVector> points_outside(const BasinGrid& grid, const std::vector<StateVector>& points) {
  std::vector<StateVector> out;
  for (const StateVector& p : points)
    if (!grid.locate(p)) out.push_back(p);
  return out;
}

BasinGrid cell_mapping_grid(const WalkerModel& model, const CellMappingOptions& opt) {
  const int sd = model.section_dim();
  BasinGrid g = opt.grid;
  if (opt.depth == 0 || g.dim() >= sd) return g;
  const SectionBox box = model.plausible_section_box(opt.slope);
  const StateVector width = box.hi - box.lo;
  if (!g.direction_mode()) {
    for (int i = 0; i < sd; ++i) {
      bool used = false;
      for (const auto& a : g.axes) used = used || a.coordinate == i;
      if (used) continue;
      const double h = opt.depth_span.value_or(width[i] / 8.0);
      BasinAxis a;
      a.coordinate = i;
      std::vector<double> offsets;
      for (const StateVector& p : opt.hold) offsets.push_back(p[i] - g.base[i]);
      const auto [half, cells] = widened(h, opt.depth, offsets);
      a.lo = g.base[i] - half;
      a.hi = g.base[i] + half;
      a.cells = cells;
      g.axes.push_back(a);
    }
    return g;
  }
  // Direction mode: unit normals of the plane (the complement of the directions' span).
  Eigen::MatrixXd D(sd, g.dim());
  for (int k = 0; k < g.dim(); ++k) D.col(k) = Eigen::VectorXd(g.axes[static_cast<std::size_t>(k)].direction);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(D);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(sd, sd);
  for (int k = g.dim(); k < sd; ++k) {
    BasinAxis a;
    a.direction = Q.col(k);
    double h = 0.0;
    for (int i = 0; i < sd; ++i) h = std::max(h, std::abs(a.direction[i]) * width[i] / 8.0);
    h = opt.depth_span.value_or(h);
    std::vector<double> offsets;
    for (const StateVector& p : opt.hold) offsets.push_back((p - g.base).dot(a.direction));
    const auto [half, cells] = widened(h, opt.depth, offsets);
    a.lo = -half;
    a.hi = half;
    a.cells = cells;
    g.axes.push_back(a);
  }
  return g;
}

int CellMappingOptions::resolved_threads() const { return workers({threads, nullptr}, grid.row_count()); }

// ---- graph analyses -----------------------------------------------------------------------

SimpleCellAnalysis analyze_simple_cell_map(const std::vector<long>& image, const std::vector<int>& weight) {
  const long n = static_cast<long>(image.size());
  detail::DirectedGraph g;
  g.n = n;
  g.ptr.resize(static_cast<std::size_t>(n) + 1);
  g.succ = image;
  for (long i = 0; i <= n; ++i) g.ptr[static_cast<std::size_t>(i)] = i;
  const detail::Components comp = detail::strongly_connected_components(g);
  std::vector<char> closed(static_cast<std::size_t>(comp.count), 1);
  for (long i = 0; i < n; ++i)
    if (comp.component[static_cast<std::size_t>(image[static_cast<std::size_t>(i)])] != comp.component[static_cast<std::size_t>(i)])
      closed[static_cast<std::size_t>(comp.component[static_cast<std::size_t>(i)])] = 0;
  SimpleCellAnalysis a;
  a.group.assign(static_cast<std::size_t>(n), -1);
  a.steps.assign(static_cast<std::size_t>(n), 0);
  a.last.assign(static_cast<std::size_t>(n), -1);
  std::vector<long> group_of_comp(static_cast<std::size_t>(comp.count), -1);
  for (long i = 0; i < n; ++i) {
    const long c = comp.component[static_cast<std::size_t>(i)];
    if (!closed[static_cast<std::size_t>(c)]) continue;
    if (group_of_comp[static_cast<std::size_t>(c)] < 0) {
      group_of_comp[static_cast<std::size_t>(c)] = static_cast<long>(a.groups.size());
      a.groups.emplace_back();
    }
    const long gi = group_of_comp[static_cast<std::size_t>(c)];
    a.groups[static_cast<std::size_t>(gi)].push_back(i);
    a.group[static_cast<std::size_t>(i)] = gi;
    a.last[static_cast<std::size_t>(i)] = i;
  }
  // Every other node's chain ends in a group: follow it, then unwind the path.
  std::vector<long> path;
  for (long i = 0; i < n; ++i) {
    if (a.group[static_cast<std::size_t>(i)] >= 0) continue;
    path.clear();
    long u = i;
    while (a.group[static_cast<std::size_t>(u)] < 0) {
      path.push_back(u);
      u = image[static_cast<std::size_t>(u)];
    }
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const long v = *it, nx = image[static_cast<std::size_t>(v)];
      a.group[static_cast<std::size_t>(v)] = a.group[static_cast<std::size_t>(nx)];
      a.steps[static_cast<std::size_t>(v)] = weight[static_cast<std::size_t>(v)] + a.steps[static_cast<std::size_t>(nx)];
      const bool nx_in_group = closed[static_cast<std::size_t>(comp.component[static_cast<std::size_t>(nx)])];
      a.last[static_cast<std::size_t>(v)] = nx_in_group ? v : a.last[static_cast<std::size_t>(nx)];
    }
  }
  return a;
}

MarkovAnalysis analyze_markov_chain(long n, const std::vector<Transition>& t) {
  detail::DirectedGraph g;
  g.n = n;
  g.ptr.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const Transition& x : t)
    if (x.p > 0.0) ++g.ptr[static_cast<std::size_t>(x.from) + 1];
  for (long i = 0; i < n; ++i) g.ptr[static_cast<std::size_t>(i) + 1] += g.ptr[static_cast<std::size_t>(i)];
  g.succ.resize(static_cast<std::size_t>(g.ptr.back()));
  std::vector<long> fill(g.ptr.begin(), g.ptr.end() - 1);
  for (const Transition& x : t)
    if (x.p > 0.0) g.succ[static_cast<std::size_t>(fill[static_cast<std::size_t>(x.from)]++)] = x.to;
  const detail::Components comp = detail::strongly_connected_components(g);
  std::vector<char> closed(static_cast<std::size_t>(comp.count), 1);
  for (long i = 0; i < n; ++i)
    for (long k = g.ptr[static_cast<std::size_t>(i)]; k < g.ptr[static_cast<std::size_t>(i) + 1]; ++k)
      if (comp.component[static_cast<std::size_t>(g.succ[static_cast<std::size_t>(k)])] != comp.component[static_cast<std::size_t>(i)])
        closed[static_cast<std::size_t>(comp.component[static_cast<std::size_t>(i)])] = 0;
  MarkovAnalysis a;
  a.persistent_of.assign(static_cast<std::size_t>(n), -1);
  std::vector<long> group_of_comp(static_cast<std::size_t>(comp.count), -1);
  for (long i = 0; i < n; ++i) {
    const long c = comp.component[static_cast<std::size_t>(i)];
    if (!closed[static_cast<std::size_t>(c)]) continue;
    if (group_of_comp[static_cast<std::size_t>(c)] < 0) {
      group_of_comp[static_cast<std::size_t>(c)] = static_cast<long>(a.persistent.size());
      a.persistent.emplace_back();
    }
    a.persistent[static_cast<std::size_t>(group_of_comp[static_cast<std::size_t>(c)])].push_back(i);
    a.persistent_of[static_cast<std::size_t>(i)] = group_of_comp[static_cast<std::size_t>(c)];
  }
  return a;
}

std::vector<double> absorption_probabilities(long n, const std::vector<Transition>& t, const MarkovAnalysis& a,
                                             const std::vector<std::vector<long>>& classes) {
  const int m = static_cast<int>(classes.size());
  std::vector<int> class_of_group(a.persistent.size(), -1);
  for (int k = 0; k < m; ++k)
    for (long g : classes[static_cast<std::size_t>(k)]) class_of_group[static_cast<std::size_t>(g)] = k;
  std::vector<long> index(static_cast<std::size_t>(n), -1);
  long nt = 0;
  for (long i = 0; i < n; ++i)
    if (a.persistent_of[static_cast<std::size_t>(i)] < 0) index[static_cast<std::size_t>(i)] = nt++;
  detail::Triplets A;
  A.n = nt;
  for (long i = 0; i < n; ++i)
    if (index[static_cast<std::size_t>(i)] >= 0) {
      A.row.push_back(index[static_cast<std::size_t>(i)]);
      A.col.push_back(index[static_cast<std::size_t>(i)]);
      A.val.push_back(1.0);
    }
  std::vector<double> b(static_cast<std::size_t>(nt) * static_cast<std::size_t>(m), 0.0);
  for (const Transition& x : t) {
    const long r = index[static_cast<std::size_t>(x.from)];
    if (r < 0 || x.p == 0.0) continue;
    const long c = index[static_cast<std::size_t>(x.to)];
    if (c >= 0) {
      A.row.push_back(r);
      A.col.push_back(c);
      A.val.push_back(-x.p);
    } else {
      const int k = class_of_group[static_cast<std::size_t>(a.persistent_of[static_cast<std::size_t>(x.to)])];
      if (k >= 0) b[static_cast<std::size_t>(k) * static_cast<std::size_t>(nt) + static_cast<std::size_t>(r)] += x.p;
    }
  }
  const std::vector<double> x = detail::sparse_lu_solve(A, b, m);
  std::vector<double> out(static_cast<std::size_t>(n) * static_cast<std::size_t>(m), 0.0);
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < m; ++k) {
      const std::size_t o = static_cast<std::size_t>(k) * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
      const long r = index[static_cast<std::size_t>(i)];
      if (r >= 0)
        out[o] = std::clamp(x[static_cast<std::size_t>(k) * static_cast<std::size_t>(nt) + static_cast<std::size_t>(r)], 0.0, 1.0);
      else
        out[o] = class_of_group[static_cast<std::size_t>(a.persistent_of[static_cast<std::size_t>(i)])] == k ? 1.0 : 0.0;
    }
  return out;
}

// ---- the basin map ------------------------------------------------------------------------

namespace {

// A slice mapped through the box it is embedded in (cell_mapping_grid): the box's middle layer.
BasinMap slice_of_box_map(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                          const CellMappingOptions& opt, const CellMappingHooks& hooks) {
  CellMappingOptions box = opt;
  box.grid = cell_mapping_grid(*model, opt);
  box.depth = 0;
  box.grid.validate(*model);
  const BasinMap full = cell_mapping_basin_map(model, integrator, ctl, box, hooks);
  BasinMap m;
  m.method = full.method;
  m.grid = opt.grid;
  m.slope = opt.slope;
  m.cells.assign(static_cast<std::size_t>(opt.grid.cell_count()), CellOutcome{});
  m.row_done.assign(static_cast<std::size_t>(opt.grid.row_count()), full.complete() ? 1 : 0);
  if (!full.complete()) return m;
  long idx[3] = {0, 0, 0};
  for (int k = opt.grid.dim(); k < box.grid.dim(); ++k) idx[k] = opt.depth / 2;
  for (long c = 0; c < opt.grid.cell_count(); ++c) {
    long sub[3] = {0, 0, 0};
    opt.grid.index(c, sub);
    for (int k = 0; k < opt.grid.dim(); ++k) idx[k] = sub[k];
    m.cells[static_cast<std::size_t>(c)] = full.cells[static_cast<std::size_t>(box.grid.cell(idx))];
  }
  finalize_attractor_ids(m, full.attractors);
  return m;
}

// A point of a row to map one step.
struct RowPoint {
  long cell;
  bool centre, sample;  // the cell's image; one of its gcm samples (a sampled centre is both)
  StateVector x;
};

// One cell map of a grid, in named steps: 1. map every cell one step (map_cells); 2. the simple
// cell mapping of the centres and what each periodic group is (identify_groups); then either the
// cells' outcomes from it (simple_outcomes) or, for the generalized method, 3. the Markov chain
// with the attractors' cells absorbing and the absorption probabilities (generalized_outcomes).
class CellMapRun {
 public:
  CellMapRun(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
             const CellMappingOptions& opt, const CellMappingHooks& hooks)
      : model_(model), integrator_(integrator), ctl_(ctl), opt_(opt), hooks_(hooks), grid_(opt.grid),
        N_(grid_.cell_count()), rows_(grid_.row_count()), len_(grid_.row_length()), sinks_(N_), nodes_(N_ + 3),
        gcm_(opt.method == CellMappingMethod::generalized), d_(grid_.dim()), unused_(opt.follow.match_tol()),
        image_(static_cast<std::size_t>(nodes_)), weight_(static_cast<std::size_t>(nodes_), 0),
        reason_(static_cast<std::size_t>(N_), FallReason::none),
        sample_reason_(gcm_ ? static_cast<std::size_t>(N_) : 0, FallReason::none),
        invalid_(static_cast<std::size_t>(N_), 0), row_transitions_(gcm_ ? static_cast<std::size_t>(rows_) : 0),
        mid_((opt.samples - 1) / 2), centre_sampled_(opt.samples % 2 == 1),
        // Items are blocks of rows: a row of a fine 3-D box is a fraction of a millisecond, too
        // little to travel to another process alone.
        block_(std::max<long>(1, rows_ / 512)), blocks_((rows_ + block_ - 1) / block_) {
    for (int k = 0; k < d_; ++k) per_cell_ *= gcm_ ? opt.samples : 1;
    m_.method = to_string(opt.method);
    m_.grid = grid_;
    m_.slope = opt.slope;
    m_.cells.assign(static_cast<std::size_t>(N_), CellOutcome{});
    m_.row_done.assign(static_cast<std::size_t>(rows_), 0);
  }

  BasinMap run() {
    map_cells();
    // The other processes commit no row (they only map the rows they are sent): the analysis is
    // the gathering process's.
    if (!m_.complete()) return std::move(m_);
    // 2. Simple cell mapping of the centres: periodic groups (closed strongly connected
    //    components) and what each is: a sink, an attractor, or cells that fall or walk on.
    for (long s : {sinks_.fell, sinks_.invalid, sinks_.outside}) image_[static_cast<std::size_t>(s)] = s;
    const SimpleCellAnalysis sca = analyze_simple_cell_map(image_, weight_);
    const std::vector<GroupOutcome> periodic = identify_groups(sca.groups);
    if (gcm_) generalized_outcomes(sca, periodic);
    else simple_outcomes(sca, periodic);
    finalize_attractor_ids(m_, attractors_);
    return std::move(m_);
  }

 private:
  std::unique_ptr<CellFollower> make_follower() {
    // Followers start on a registry of their own, unused: each unit of work restarts them.
    return std::make_unique<CellFollower>(model_, integrator_, ctl_, opt_.slope, opt_.follow, unused_);
  }
  std::pair<long, long> rows_of(long b) const { return {b * block_, std::min(rows_, (b + 1) * block_)}; }

  // ---- 1. every cell mapped one step ----

  // Maps every cell one step: its centre (simple cell mapping), and for the generalized method
  // also its samples^dim sub-cell points (the centre is one of them for an odd count).
  void map_cells() {
    const ParallelOptions mapping{opt_.threads, hooks_.stop};
    WorkerLocal<CellFollower> mappers(mapping, blocks_, [this] { return make_follower(); });
    // Blocks mapped on other processes travel as their index; their images and transitions come
    // back as their bits, so the graph is the one this process would have built.
    RemoteItems remote;
    remote.task = id_task("CTSK", [](long b) { return b; });
    remote.run = [&](const std::string& task, int worker) {
      return encode_block(read_id_task(task, "CTSK", blocks_, "block of rows"), mappers.get(worker));
    };
    remote.accept = [&](long b, const std::string& result) { accept_block(b, result); };
    distributed_for(blocks_, mapping, hooks_.distributor, [&](long b, int worker) {
      const auto [first, last] = rows_of(b);
      for (long row = first; row < last; ++row) commit_row(row, map_row(row, mappers.get(worker)));
    }, remote);
  }

  // The points of a row to map: each cell's centre, and for the gcm its samples (the centre among
  // them for an odd count). A cell whose centre is not a valid start goes to the invalid sink at
  // once (its transition into `local`).
  std::vector<RowPoint> row_points(long row, std::vector<Transition>& local) {
    std::vector<RowPoint> points;
    for (long c = row * len_; c < (row + 1) * len_; ++c) {
      const StateVector centre = grid_.centre_point(c);
      if (model_->invalid_start(centre, opt_.slope)) {
        invalid_[static_cast<std::size_t>(c)] = 1;
        image_[static_cast<std::size_t>(c)] = sinks_.invalid;
        if (gcm_) local.push_back({c, sinks_.invalid, 1.0});
        continue;
      }
      if (!gcm_ || !centre_sampled_) points.push_back({c, true, false, centre});
      if (gcm_) add_samples(c, centre, points);
    }
    return points;
  }

  void add_samples(long c, const StateVector& centre, std::vector<RowPoint>& points) const {
    long idx[3] = {0, 0, 0};
    grid_.index(c, idx);
    for (long q = 0; q < per_cell_; ++q) {
      double t[3] = {0, 0, 0};
      long r = q;
      bool is_centre = centre_sampled_;
      for (int k = 0; k < d_; ++k) {
        const long sub = r % opt_.samples;
        r /= opt_.samples;
        is_centre = is_centre && sub == mid_;
        const BasinAxis& a = grid_.axes[static_cast<std::size_t>(k)];
        t[k] = a.lo + grid_.cell_width(k) * (static_cast<double>(idx[k]) +
                                             (static_cast<double>(sub) + 0.5) / static_cast<double>(opt_.samples));
      }
      // A centre sampled by the gcm counts both as the cell's image and as one of its samples.
      points.push_back({c, is_centre, true, is_centre ? centre : grid_.point(t)});
    }
  }

  // Where each point goes: a cell of the grid, or a sink (fell; outside once it has spent
  // outside_steps steps off the grid); a point that is not a valid start goes to the invalid sink.
  std::vector<Image> step_points(CellFollower& f, const std::vector<RowPoint>& points) const {
    std::vector<Image> images(points.size());
    std::vector<long> todo;  // the points that are valid starts
    for (std::size_t i = 0; i < points.size(); ++i)
      if (model_->invalid_start(points[i].x, opt_.slope)) images[i] = {sinks_.invalid, 0, FallReason::none};
      else todo.push_back(static_cast<long>(i));
    f.step_all([&](long j) { return points[static_cast<std::size_t>(todo[static_cast<std::size_t>(j)])].x; },
               static_cast<long>(todo.size()), [&](long j, int w, const StepResult& r) {
                 Image& im = images[static_cast<std::size_t>(todo[static_cast<std::size_t>(j)])];
                 if (!r.walked()) im = {sinks_.fell, w, r.reason};
                 else if (const auto cell = grid_.locate(r.section)) im = {*cell, w, FallReason::none};
                 else if (w > opt_.outside_steps) im = {sinks_.outside, w, FallReason::none};
                 else return true;
                 return false;
               });
    return images;
  }

  // Per cell: the centre's image, and for the gcm the shares of its samples' images (into `local`).
  void record_images(const std::vector<RowPoint>& points, const std::vector<Image>& images,
                     std::vector<Transition>& local) {
    std::map<long, int> counts;
    std::map<FallReason, int> reasons;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const RowPoint& p = points[i];
      const Image& im = images[i];
      if (p.centre) {
        image_[static_cast<std::size_t>(p.cell)] = im.node;
        weight_[static_cast<std::size_t>(p.cell)] = im.steps;
        reason_[static_cast<std::size_t>(p.cell)] = im.reason;
      }
      if (!p.sample) continue;
      ++counts[im.node];
      if (im.node == sinks_.fell) ++reasons[im.reason];
      if (i + 1 < points.size() && points[i + 1].cell == p.cell) continue;
      for (const auto& [to, n] : counts)
        local.push_back({p.cell, to, static_cast<double>(n) / static_cast<double>(per_cell_)});
      int best = 0;
      for (const auto& [why, n] : reasons)
        if (n > best) best = n, sample_reason_[static_cast<std::size_t>(p.cell)] = why;
      counts.clear();
      reasons.clear();
    }
  }

  // A row's images (written into image, weight, reason, invalid, sample_reason) and, for the gcm,
  // its transitions (returned).
  std::vector<Transition> map_row(long row, CellFollower& f) {
    f.restart(unused_);  // fresh controllers: a row's images depend on nothing mapped before
    std::vector<Transition> local;
    const std::vector<RowPoint> points = row_points(row, local);
    record_images(points, step_points(f, points), local);
    // In cell order, as the Markov chain's analysis always received them (the cells whose
    // centre is invalid went in first, above).
    std::stable_sort(local.begin(), local.end(), [](const Transition& a, const Transition& b) { return a.from < b.from; });
    return local;
  }

  void commit_row(long row, std::vector<Transition> local) {
    std::lock_guard<std::mutex> lock(mu_);
    if (gcm_) row_transitions_[static_cast<std::size_t>(row)] = std::move(local);
    m_.row_done[static_cast<std::size_t>(row)] = 1;
    if (hooks_.on_cells_mapped) hooks_.on_cells_mapped(len_);
  }

  // A block of rows mapped for another process: its cells' images and its transitions, as bits.
  std::string encode_block(long b, CellFollower& f) {
    SectionWriter w("CRES");
    w.pod(static_cast<std::int64_t>(b));
    const auto [first, last] = rows_of(b);
    for (long row = first; row < last; ++row) {
      const std::vector<Transition> local = map_row(row, f);
      for (long c = row * len_; c < (row + 1) * len_; ++c) {
        const auto i = static_cast<std::size_t>(c);
        w.pod(static_cast<std::int64_t>(image_[i]));
        w.pod(static_cast<std::int32_t>(weight_[i]));
        w.pod(reason_[i]);
        w.flag(invalid_[i] != 0);
        if (gcm_) w.pod(sample_reason_[i]);
      }
      w.pod(static_cast<std::uint64_t>(local.size()));
      for (const Transition& t : local) {
        w.pod(static_cast<std::int64_t>(t.from));
        w.pod(static_cast<std::int64_t>(t.to));
        w.pod(t.p);
      }
    }
    return section_bytes(w);
  }

  // A block of rows another process mapped (encode_block there), committed as if mapped here.
  void accept_block(long b, const std::string& result) {
    SectionReader r = read_section_bytes(result, "CRES");
    if (r.pod<std::int64_t>() != b) r.corrupt("the images of another block of rows");
    auto node = [&](std::int64_t v) {
      if (v < 0 || v >= nodes_) r.corrupt("an image outside the graph");
      return static_cast<long>(v);
    };
    const auto [first, last] = rows_of(b);
    std::vector<std::vector<Transition>> kept;
    for (long row = first; row < last; ++row) {
      for (long c = row * len_; c < (row + 1) * len_; ++c) {
        const auto i = static_cast<std::size_t>(c);
        image_[i] = node(r.pod<std::int64_t>());
        weight_[i] = r.pod<std::int32_t>();
        reason_[i] = r.pod<FallReason>();
        invalid_[i] = r.flag() ? 1 : 0;
        if (gcm_) sample_reason_[i] = r.pod<FallReason>();
      }
      std::vector<Transition> local(r.count(3 * sizeof(std::int64_t)));
      for (Transition& t : local) {
        t.from = node(r.pod<std::int64_t>());
        t.to = node(r.pod<std::int64_t>());
        t.p = r.pod<double>();
      }
      kept.push_back(std::move(local));
    }
    r.finish();
    for (long row = first; row < last; ++row) commit_row(row, std::move(kept[static_cast<std::size_t>(row - first)]));
  }

  // ---- 2. what each group of cells is ----

  // The outcome of each group: a sink's, or (in parallel, with the result of identifying them in
  // order) an attractor's, registered by the group that found it first in that order.
  std::vector<GroupOutcome> identify_groups(const std::vector<std::vector<long>>& groups) {
    std::vector<GroupOutcome> outcome(groups.size());
    std::vector<long> todo;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const long first = groups[g].front();
      if (first == sinks_.fell)
        outcome[g].o.label = CellLabel::fell;
      else if (first == sinks_.invalid)
        outcome[g].o.label = CellLabel::invalid;
      else if (first == sinks_.outside)
        outcome[g].o.label = CellLabel::outside;
      else
        todo.push_back(static_cast<long>(g));
    }
    const long n = static_cast<long>(todo.size());
    OrderedAttractorDiscovery discovery(opt_.follow.match_tol(), n, attractors_);
    const ParallelOptions popt{opt_.threads, nullptr};
    WorkerLocal<CellFollower> followers(popt, n, [this] { return make_follower(); });
    parallel_for(n, popt, [&](long i, int worker) {
      CellFollower& f = followers.get(worker);
      discovery.process(i, [&](long item, AttractorRegistry& registry) {
        f.restart(registry);
        const std::size_t g = static_cast<std::size_t>(todo[static_cast<std::size_t>(item)]);
        outcome[g] = identify_group(f, registry, grid_, groups[g], N_, opt_.follow);
      });
    });
    attractors_ = discovery.attractors();
    return outcome;
  }

  // Simple cell mapping: each cell takes its periodic group's outcome.
  void simple_outcomes(const SimpleCellAnalysis& sca, const std::vector<GroupOutcome>& periodic) {
    for (long c = 0; c < N_; ++c) {
      CellOutcome& o = m_.cells[static_cast<std::size_t>(c)];
      if (invalid_[static_cast<std::size_t>(c)]) {
        o.label = CellLabel::invalid;
        continue;
      }
      const long g = sca.group[static_cast<std::size_t>(c)];
      const long steps = sca.steps[static_cast<std::size_t>(c)];
      const CellOutcome& go = periodic[static_cast<std::size_t>(g)].o;
      o.label = go.label;
      if (go.label == CellLabel::converged) {
        o.attractor = go.attractor;
        o.steps_to_converge = static_cast<int>(steps);
      } else if (go.label == CellLabel::fell) {
        if (sca.groups[static_cast<std::size_t>(g)].front() == sinks_.fell) {
          o.fall_reason = reason_[static_cast<std::size_t>(sca.last[static_cast<std::size_t>(c)])];
          o.steps_to_fall = static_cast<int>(steps);
        } else {  // a group whose own cells fall when walked
          o.fall_reason = go.fall_reason;
          o.steps_to_fall = static_cast<int>(steps) + std::max(0, go.steps_to_fall);
        }
      }
    }
  }

  // ---- 3. the generalized method's Markov chain ----

  // 3. Generalized: the cells holding a point of an attractor found above absorb (a basin thinner
  //    than a cell leaks probability, so its group of cells would not be closed), then the closed
  //    classes of the chain (cs_dl_scc again) and the absorption probabilities (UMFPACK).
  void generalized_outcomes(const SimpleCellAnalysis& sca, const std::vector<GroupOutcome>& periodic) {
    const std::map<long, int> attractor_cell = attractor_cells(sca, periodic);
    const std::vector<Transition> trans = chain_transitions(attractor_cell);
    const MarkovAnalysis ma = analyze_markov_chain(nodes_, trans);
    const std::vector<GroupOutcome> persistent = persistent_outcomes(ma, attractor_cell);
    // Outcome classes, in a fixed order: attractors (attractor_less), fell, walking, outside, invalid.
    std::vector<OutcomeKey> keys = outcome_keys(persistent);
    std::vector<std::vector<long>> classes(keys.size());
    for (std::size_t g = 0; g < persistent.size(); ++g)
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (keys[k].label == persistent[g].o.label && keys[k].attractor == persistent[g].o.attractor)
          classes[k].push_back(static_cast<long>(g));
    absorbed_outcomes(keys, absorption_probabilities(nodes_, trans, ma, classes));
  }

  // Cell -> provisional attractor id of the cells that hold a point of an attractor's orbit.
  std::map<long, int> attractor_cells(const SimpleCellAnalysis& sca, const std::vector<GroupOutcome>& periodic) const {
    std::map<long, int> attractor_cell;
    for (std::size_t g = 0; g < sca.groups.size(); ++g) {
      const CellOutcome& go = periodic[g].o;
      if (go.label != CellLabel::converged) continue;
      bool placed = false;
      for (const Attractor& a : attractors_)
        if (a.id == go.attractor)
          for (const StateVector& q : a.orbit)
            if (const auto c = grid_.locate(q); c && !invalid_[static_cast<std::size_t>(*c)]) {
              attractor_cell.emplace(*c, a.id);
              placed = true;
            }
      if (!placed)  // the orbit lies outside the grid: its periodic group stands in for it
        for (long c : sca.groups[g]) attractor_cell.emplace(c, go.attractor);
    }
    return attractor_cell;
  }

  // The chain: the rows' transitions but those out of an attractor's cells, which (and the sinks)
  // absorb. The rows' transitions are released as they are taken.
  std::vector<Transition> chain_transitions(const std::map<long, int>& attractor_cell) {
    std::vector<Transition> trans;
    std::size_t total = 3 + attractor_cell.size();
    for (const auto& r : row_transitions_) total += r.size();
    trans.reserve(total);
    for (auto& r : row_transitions_) {
      for (const Transition& x : r)
        if (!attractor_cell.count(x.from)) trans.push_back(x);
      std::vector<Transition>().swap(r);
    }
    for (const auto& [c, id] : attractor_cell) trans.push_back({c, c, 1.0});
    for (long s : {sinks_.fell, sinks_.invalid, sinks_.outside}) trans.push_back({s, s, 1.0});
    return trans;
  }

  // What each closed class of the chain is: an attractor's absorbing cell, or identified anew.
  std::vector<GroupOutcome> persistent_outcomes(const MarkovAnalysis& ma, const std::map<long, int>& attractor_cell) {
    std::vector<GroupOutcome> persistent(ma.persistent.size());
    std::vector<std::vector<long>> unknown;
    std::vector<std::size_t> where;
    for (std::size_t g = 0; g < ma.persistent.size(); ++g) {
      const long first = ma.persistent[g].front();
      if (const auto it = attractor_cell.find(first); it != attractor_cell.end() && ma.persistent[g].size() == 1) {
        persistent[g].o.label = CellLabel::converged;
        persistent[g].o.attractor = it->second;
      } else {
        unknown.push_back(ma.persistent[g]);
        where.push_back(g);
      }
    }
    const std::vector<GroupOutcome> found = identify_groups(unknown);
    for (std::size_t i = 0; i < found.size(); ++i) persistent[where[i]] = found[i];
    return persistent;
  }

  struct OutcomeKey {
    CellLabel label;
    int attractor;
  };

  // The outcome classes in a fixed order: attractors (attractor_less), fell, walking, outside, invalid.
  std::vector<OutcomeKey> outcome_keys(const std::vector<GroupOutcome>& persistent) const {
    std::map<int, const Attractor*> by_id;
    for (const auto& a : attractors_) by_id[a.id] = &a;
    std::vector<int> ids;
    for (const auto& go : persistent)
      if (go.o.label == CellLabel::converged && std::find(ids.begin(), ids.end(), go.o.attractor) == ids.end())
        ids.push_back(go.o.attractor);
    std::sort(ids.begin(), ids.end(), [&](int x, int y) { return attractor_less(*by_id.at(x), *by_id.at(y)); });
    std::vector<OutcomeKey> keys;
    for (int id : ids) keys.push_back({CellLabel::converged, id});
    for (CellLabel l : {CellLabel::fell, CellLabel::walking, CellLabel::outside, CellLabel::invalid}) keys.push_back({l, 0});
    return keys;
  }

  // Each cell takes the class it is most likely absorbed into (p: class-major, nodes per class).
  void absorbed_outcomes(const std::vector<OutcomeKey>& keys, const std::vector<double>& p) {
    const auto n = static_cast<std::size_t>(nodes_);
    for (long c = 0; c < N_; ++c) {
      CellOutcome& o = m_.cells[static_cast<std::size_t>(c)];
      if (invalid_[static_cast<std::size_t>(c)]) {
        o.label = CellLabel::invalid;
        continue;
      }
      std::size_t best = 0;
      for (std::size_t k = 1; k < keys.size(); ++k)
        if (p[k * n + static_cast<std::size_t>(c)] > p[best * n + static_cast<std::size_t>(c)]) best = k;
      o.label = keys[best].label;
      o.attractor = keys[best].attractor;
      o.probability = p[best * n + static_cast<std::size_t>(c)];
      if (o.label == CellLabel::fell) o.fall_reason = sample_reason_[static_cast<std::size_t>(c)];
    }
  }

  const ModelPtr& model_;
  const IntegratorOptions& integrator_;
  const Controller& ctl_;
  const CellMappingOptions& opt_;
  const CellMappingHooks& hooks_;
  const BasinGrid& grid_;
  const long N_, rows_, len_;
  const CellSinks sinks_;
  const long nodes_;
  const bool gcm_;
  const int d_;
  long per_cell_ = 1;
  AttractorRegistry unused_;
  std::vector<Attractor> attractors_;  // found so far, in id order: grown by each identification of groups
  // What map_cells finds for each cell (image and weight also for the sinks).
  std::vector<long> image_;
  std::vector<int> weight_;
  std::vector<FallReason> reason_;
  std::vector<FallReason> sample_reason_;
  std::vector<char> invalid_;
  std::vector<std::vector<Transition>> row_transitions_;
  const int mid_;
  const bool centre_sampled_;
  const long block_, blocks_;
  std::mutex mu_;
  BasinMap m_;
};

}  // namespace

BasinMap cell_mapping_basin_map(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                                const CellMappingOptions& opt, const CellMappingHooks& hooks) {
  opt.validate(*model);
  // Map the box the slice is embedded in, then read off its middle layer.
  BasinMap m = opt.depth > 0 && opt.grid.dim() < model->section_dim() ? slice_of_box_map(model, integrator, ctl, opt, hooks)
                                                                       : CellMapRun(model, integrator, ctl, opt, hooks).run();
  // Interrupted: no cell was labelled (labels come from the analysis of the whole map).
  if (!m.complete()) m.mark_unfinished(true);
  return m;
}

nlohmann::json cell_mapping_parameters(const WalkerModel& model, const Controller& ctl,
                                       const IntegratorOptions& integrator, const CellMappingOptions& opt) {
  nlohmann::json j = run_identity(model, ctl, integrator);
  j["method"] = to_string(opt.method);
  j["slope"] = opt.slope;
  j["grid"] = opt.grid.to_json(model);
  j["samples_per_axis"] = opt.method == CellMappingMethod::generalized ? nlohmann::json(opt.samples) : nlohmann::json(1);
  j["outside_steps"] = opt.outside_steps;
  j["follow"] = follow_options_json(opt.follow);
  const BasinGrid g = cell_mapping_grid(model, opt);
  j["mapped_grid"] = g.dim() > opt.grid.dim() ? g.to_json(model) : nlohmann::json(nullptr);
  return j;
}

}  // namespace saunter::analysis
