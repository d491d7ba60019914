#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/analysis/basin_map.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>

#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/control/controller.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/parallel.hpp"
#include "saunter/util/section_bytes.hpp"
#include "detail/item_codec.hpp"

namespace saunter::analysis {

std::string to_string(CellLabel l) {
  switch (l) {
    case CellLabel::converged: return "converged";
    case CellLabel::walking: return "walking";
    case CellLabel::fell: return "fell";
    case CellLabel::invalid: return "invalid";
    case CellLabel::outside: return "outside";
    case CellLabel::unfinished: return "unfinished";
  }
  return "unknown";
}

std::optional<CellLabel> parse_cell_label(const std::string& s) {
  for (CellLabel l : {CellLabel::converged, CellLabel::walking, CellLabel::fell, CellLabel::invalid, CellLabel::outside,
                      CellLabel::unfinished})
    if (to_string(l) == s) return l;
  return std::nullopt;
}

void FollowOptions::validate() const {
  if (max_steps < 1 || max_steps > 1'000'000)
    throw OptionError("max_steps", std::to_string(max_steps), "must be in [1, 1000000]");
  if (!(std::isfinite(convergence_tol) && convergence_tol > 0.0 && convergence_tol < 1.0))
    throw OptionError("convergence_tol", format_g(convergence_tol), "must be in (0, 1)");
  if (max_period < 1 || max_period > 64)
    throw OptionError("max_period", std::to_string(max_period), "must be in [1, 64]");
  newton.validate();
  validate_lanes(lanes);
}

nlohmann::json follow_options_json(const FollowOptions& f) {
  return {{"max_steps", f.max_steps},
          {"convergence_tol", f.convergence_tol},
          {"max_period", f.max_period},
          {"newton_tolerance", f.newton.tolerance},
          {"newton_max_iterations", f.newton.max_iterations}};
}

// ---- one start ----------------------------------------------------------------------------

CellFollower::CellFollower(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                           double slope, const FollowOptions& opt, AttractorRegistry& registry)
    : map_(model, integrator),
      proto_(ctl.clone()),
      ctl_(ctl.clone()),
      polish_ctl_(ctl.clone()),
      slope_(slope),
      opt_(opt),
      registry_(&registry) {
  walk_.hist.reserve(static_cast<std::size_t>(std::min<long>(opt.max_steps + 1, 100000)));
  const int lanes = resolve_lanes(opt.lanes);
  if (EnsembleStepMap::supports(*model, ctl, integrator, lanes))
    ensemble_ = std::make_unique<EnsembleStepMap>(model, integrator, lanes, !ctl.is_passive());
}

CellFollower::~CellFollower() = default;

void CellFollower::restart(AttractorRegistry& registry) {
  ctl_ = proto_->clone();
  polish_ctl_ = proto_->clone();
  registry_ = &registry;
  known_.clear();
  known_version_ = -1;  // versions of different registries are not comparable
}

int CellFollower::near_known(const StateVector& s, double* dist) {
  const long v = registry_->version();
  if (v != known_version_) {
    known_ = registry_->snapshot();
    known_version_ = v;
  }
  // The closest attractor within the tolerance, so that the answer does not depend on the order
  // in which the threads registered them.
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (const Attractor& a : known_) {
    const double d = distance_to_orbit(s, a);
    if (d < opt_.convergence_tol && d < best_d) best = a.id, best_d = d;
  }
  if (dist) *dist = best_d;
  return best;
}

int CellFollower::polish(const StateVector& s, int period) {
  NewtonOptions no = opt_.newton;
  no.period = period;
  FixedPoint fp = find_fixed_point(map_, s, slope_, *polish_ctl_, no);
  if (!fp.converged()) return 0;
  const int m = minimal_period(fp, opt_.match_tol());
  if (m < period) {
    no.period = m;
    fp = find_fixed_point(map_, fp.state, slope_, *polish_ctl_, no);
    if (!fp.converged()) return 0;
  }
  if (!fp.floquet.stable) return 0;
  return registry_->add(attractor_from_fixed_point(fp));
}

StepResult CellFollower::step(const StateVector& s, long step_index) {  // cell mapping
  StepResult r = map_.step(s, slope_, *ctl_, step_index);
  end_outside_starts(r);
  return r;
}

void CellFollower::end_outside_starts(StepResult& r) const {
  if (r.walked() && map_.model().invalid_start(r.section, slope_))
    // The orbit left the admissible starts (the convention of periodic_map).
    r.reason = r.section.allFinite() ? FallReason::walked_backward : FallReason::non_finite;
}

void CellFollower::step_all(const std::function<StateVector(long)>& start, long count,
                            const std::function<bool(long, int, const StepResult&)>& on_step) {
  if (!ensemble_) {
    for (long i = 0; i < count; ++i) {
      StepResult r = step(start(i), 0);
      for (int w = 1; on_step(i, w, r) && r.walked(); ++w) r = step(r.section, w);
    }
    return;
  }
  const int lanes = ensemble_->lanes();
  job_.assign(static_cast<std::size_t>(lanes), -1);
  std::vector<int> steps(static_cast<std::size_t>(lanes), 0);
  long next = 0;
  ensemble_->run(
      [&](int lane) -> std::optional<LaneStart> {
        if (next >= count) return std::nullopt;
        job_[static_cast<std::size_t>(lane)] = next;
        steps[static_cast<std::size_t>(lane)] = 0;
        return LaneStart{start(next++), slope_, ctl_.get()};  // one controller, as the scalar path
      },
      [&](int lane, const StepResult& lane_result) {
        StepResult r = lane_result;
        end_outside_starts(r);
        const int w = ++steps[static_cast<std::size_t>(lane)];
        return on_step(job_[static_cast<std::size_t>(lane)], w, r) && r.walked();
      });
}

// follow() as a resumable walk: begin() then advance() after every step, so that the same rules
// label a cell whether its steps come from StepMap one at a time or from an ensemble lane.
std::optional<CellOutcome> CellFollower::begin(Walk& w, const StateVector& s0) {
  CellOutcome out;
  if (map_.model().invalid_start(s0, slope_)) {
    out.label = CellLabel::invalid;
    return out;
  }
  if (const int id = near_known(s0)) {
    out.label = CellLabel::converged;
    out.attractor = id;
    out.steps_to_converge = 0;
    return out;
  }
  w.hist.clear();
  w.hist.push_back(s0);
  w.tried = 0;
  w.k = 0;
  return std::nullopt;
}

std::optional<CellOutcome> CellFollower::advance(Walk& w, StepResult r) {
  CellOutcome out;
  const long k = ++w.k;
  if (r.walked() && map_.model().invalid_start(r.section, slope_))
    // The orbit left the admissible starts (the convention of periodic_map).
    r.reason = r.section.allFinite() ? FallReason::walked_backward : FallReason::non_finite;
  if (!r.walked()) {
    out.label = CellLabel::fell;
    out.fall_reason = r.reason;
    out.steps_to_fall = static_cast<int>(k);
    return out;
  }
  const StateVector& s = r.section;
  w.hist.push_back(s);
  if (const int id = near_known(s)) {
    out.label = CellLabel::converged;
    out.attractor = id;
    out.steps_to_converge = static_cast<int>(k);
    return out;
  }
  const int pmax = static_cast<int>(std::min<long>(opt_.max_period, k));
  for (int p = 1; p <= pmax; ++p) {
    if (!((s - w.hist[static_cast<std::size_t>(k - p)]).cwiseAbs().maxCoeff() < opt_.convergence_tol)) continue;
    // The smallest recurring period only: a multiple of it would polish to the same orbit.
    const std::uint64_t bit = std::uint64_t{1} << (p - 1);
    if (!(w.tried & bit)) {
      w.tried |= bit;
      if (polish(s, p)) {
        // The first state of this walk within the tolerance of the (now known) attractor.
        for (long j = 0; j <= k; ++j)
          if (const int id = near_known(w.hist[static_cast<std::size_t>(j)])) {
            out.label = CellLabel::converged;
            out.attractor = id;
            out.steps_to_converge = static_cast<int>(j);
            return out;
          }
      }
    }
    break;
  }
  if (k >= opt_.max_steps) {
    out.label = CellLabel::walking;
    return out;
  }
  return std::nullopt;
}

CellOutcome CellFollower::follow(const StateVector& s0) {
  if (auto o = begin(walk_, s0)) return *o;
  for (;;) {
    const StateVector& s = walk_.hist.back();
    if (auto o = advance(walk_, map_.step(s, slope_, *ctl_, walk_.k))) return *o;
  }
}

void CellFollower::follow_all(const std::function<StateVector(long)>& start, long count,
                              const std::function<void(long, const CellOutcome&)>& done) {
  if (!ensemble_) {
    for (long i = 0; i < count; ++i) done(i, follow(start(i)));
    return;
  }
  // Lane l walks job job_[l] with walks_[l]; a finished cell hands its lane the next one.
  const int lanes = ensemble_->lanes();
  walks_.resize(static_cast<std::size_t>(lanes));
  job_.assign(static_cast<std::size_t>(lanes), -1);
  long next = 0;
  ensemble_->run(
      [&](int lane) -> std::optional<LaneStart> {
        while (next < count) {
          const long i = next++;
          Walk& w = walks_[static_cast<std::size_t>(lane)];
          const StateVector s0 = start(i);
          if (auto o = begin(w, s0)) {
            done(i, *o);
            continue;
          }
          job_[static_cast<std::size_t>(lane)] = i;
          return LaneStart{s0, slope_, ctl_.get()};
        }
        return std::nullopt;
      },
      [&](int lane, const StepResult& r) {
        const auto o = advance(walks_[static_cast<std::size_t>(lane)], r);
        if (!o) return true;
        done(job_[static_cast<std::size_t>(lane)], *o);
        return false;
      });
}

// ---- rough terrain: survival ----------------------------------------------------------------

std::optional<CellOutcome> CellFollower::survival(const StepResult& r, long k) const {
  CellOutcome out;
  if (!r.walked()) {
    out.label = CellLabel::fell;
    out.fall_reason = r.reason;
    out.steps_to_fall = static_cast<int>(k);
    return out;
  }
  if (k < opt_.max_steps) return std::nullopt;
  out.label = CellLabel::walking;
  return out;
}

void CellFollower::survive_all(const std::function<StateVector(long)>& start, long count, const Terrain& terrain,
                               std::uint64_t seed, std::uint64_t first_stream,
                               const std::function<void(long, const CellOutcome&)>& done) {
  CellOutcome invalid;
  invalid.label = CellLabel::invalid;
  const WalkerModel& model = map_.model();
  if (!ensemble_) {
    // walk() step by step, without keeping the steps.
    for (long i = 0; i < count; ++i) {
      const StateVector s0 = start(i);
      if (model.invalid_start(s0, slope_)) {
        done(i, invalid);
        continue;
      }
      TerrainStream slopes(terrain, slope_, seed, first_stream + static_cast<std::uint64_t>(i));
      double slope = slopes.next();
      StateVector x = model.section_to_state(s0, slope);
      for (long k = 1;; ++k) {
        if (k > 1) slope = slopes.next();
        const StepResult r = map_.step_from_state(x, slope, *ctl_, k - 1);
        if (auto o = survival(r, k)) {
          done(i, *o);
          break;
        }
        x = r.post_impact;
      }
    }
    return;
  }
  // Lane l walks start job_[l] on streams[l]; each step's slope is drawn before it, as in walk().
  const auto lanes = static_cast<std::size_t>(ensemble_->lanes());
  job_.assign(lanes, -1);
  std::vector<long> steps(lanes, 0);
  std::vector<std::optional<TerrainStream>> streams(lanes);
  long next = 0;
  ensemble_->run(
      [&](int lane) -> std::optional<LaneStart> {
        const auto l = static_cast<std::size_t>(lane);
        while (next < count) {
          const long i = next++;
          const StateVector s0 = start(i);
          if (model.invalid_start(s0, slope_)) {
            done(i, invalid);
            continue;
          }
          job_[l] = i;
          steps[l] = 0;
          streams[l].emplace(terrain, slope_, seed, first_stream + static_cast<std::uint64_t>(i));
          return LaneStart{s0, streams[l]->next(), ctl_.get()};  // one controller, as the scalar path
        }
        return std::nullopt;
      },
      [&](int lane, const StepResult& r) {
        const auto l = static_cast<std::size_t>(lane);
        if (auto o = survival(r, ++steps[l])) {
          done(job_[l], *o);
          return false;
        }
        ensemble_->set_next_slope(lane, streams[l]->next());
        return true;
      },
      /*from_post_impact=*/true);  // walk() chains its steps from the post-impact state
}

// ---- the map ------------------------------------------------------------------------------

void DirectBasinOptions::validate(const WalkerModel& model) const {
  if (!(std::isfinite(slope) && std::abs(slope) < std::numbers::pi / 2))
    throw OptionError("slope", format_g(slope), "must be finite with |slope| < pi/2 rad");
  grid.validate(model);
  follow.validate();
  if (by_survival()) terrain.terrain.check_length(follow.max_steps);
  if (threads < 0 || threads > 4096) throw OptionError("threads", std::to_string(threads), "must be in [0, 4096]");
}

int DirectBasinOptions::resolved_threads() const { return workers({threads, nullptr}, grid.row_count()); }

long BasinMap::finished_rows() const { return static_cast<long>(std::count(row_done.begin(), row_done.end(), 1)); }

bool BasinMap::complete() const { return finished_rows() == static_cast<long>(row_done.size()); }

void BasinMap::mark_unfinished(bool all) {
  const long rows = static_cast<long>(row_done.size());
  const long len = rows > 0 ? static_cast<long>(cells.size()) / rows : 0;
  CellOutcome none;
  none.label = CellLabel::unfinished;
  for (long r = 0; r < rows; ++r)
    if (all || !row_done[static_cast<std::size_t>(r)])
      std::fill(cells.begin() + r * len, cells.begin() + (r + 1) * len, none);
}

BasinCounts count_outcomes(const BasinMap& m) {
  BasinCounts c;
  c.per_attractor.assign(m.attractors.size(), 0);
  for (const CellOutcome& o : m.cells) {
    ++c.total;
    switch (o.label) {
      case CellLabel::converged:
        ++c.converged;
        if (o.attractor >= 1 && o.attractor <= static_cast<int>(c.per_attractor.size()))
          ++c.per_attractor[static_cast<std::size_t>(o.attractor - 1)];
        break;
      case CellLabel::walking: ++c.walking; break;
      case CellLabel::fell: ++c.fell; break;
      case CellLabel::invalid: ++c.invalid; break;
      case CellLabel::outside: ++c.outside; break;
      case CellLabel::unfinished: ++c.unfinished; break;
    }
  }
  return c;
}

void finalize_attractor_ids(BasinMap& m, const std::vector<Attractor>& registered) {
  std::map<int, long> used;
  for (const CellOutcome& o : m.cells)
    if (o.label == CellLabel::converged && o.attractor > 0) ++used[o.attractor];
  std::vector<Attractor> keep;
  for (const Attractor& a : registered)
    if (used.count(a.id)) keep.push_back(a);
  std::sort(keep.begin(), keep.end(), attractor_less);
  std::map<int, int> renumber;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    renumber[keep[i].id] = static_cast<int>(i) + 1;
    keep[i].id = static_cast<int>(i) + 1;
  }
  for (CellOutcome& o : m.cells)
    if (o.label == CellLabel::converged && o.attractor > 0) {
      auto it = renumber.find(o.attractor);
      if (it == renumber.end()) throw std::logic_error("finalize_attractor_ids: a cell refers to an unknown attractor");
      o.attractor = it->second;
    }
  m.attractors = std::move(keep);
}

BasinMap direct_basin_map(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                          const DirectBasinOptions& opt, const BasinPartial& previous, const BasinHooks& hooks) {
  opt.validate(*model);
  BasinMap m;
  m.method = "direct";
  m.grid = opt.grid;
  m.slope = opt.slope;
  const long rows = opt.grid.row_count(), len = opt.grid.row_length();
  m.cells.assign(static_cast<std::size_t>(opt.grid.cell_count()), CellOutcome{});
  m.row_done.assign(static_cast<std::size_t>(rows), 0);

  for (const auto& [row, cells] : previous.rows) {
    if (row < 0 || row >= rows || static_cast<long>(cells.size()) != len)
      throw std::invalid_argument("resumed row " + std::to_string(row) + " does not fit the grid");
    std::copy(cells.begin(), cells.end(), m.cells.begin() + row * len);
    m.row_done[static_cast<std::size_t>(row)] = 1;
  }
  std::vector<long> todo;
  for (long r = 0; r < rows; ++r)
    if (!m.row_done[static_cast<std::size_t>(r)]) todo.push_back(r);

  // The rows run in parallel, each into its own cells of m; OrderedAttractorDiscovery makes the
  // result that of running them in order (re-running the rare row that missed an attractor an
  // earlier row found) and commits them in order, which is when the hooks see them.
  const long n = static_cast<long>(todo.size());
  OrderedAttractorDiscovery discovery(
      opt.follow.match_tol(), n, previous.attractors, [&](long i, const std::vector<Attractor>& found) {
        const long row = todo[static_cast<std::size_t>(i)];
        m.row_done[static_cast<std::size_t>(row)] = 1;
        if (hooks.on_attractor)
          for (const Attractor& a : found) hooks.on_attractor(a);
        if (hooks.on_row_done)
          hooks.on_row_done(row, std::vector<CellOutcome>(m.cells.begin() + row * len, m.cells.begin() + (row + 1) * len));
      });
  const ParallelOptions popt{opt.threads, hooks.stop};
  // Rough ground: the terrain at the map's slope, kept for the run (each cell's stream points at
  // it), and the controller as the walks on it run it (blind to each step's slope without preview).
  const Terrain ground = opt.by_survival() ? opt.terrain.terrain.resolve(opt.slope) : Terrain{};
  const std::unique_ptr<Controller> viewed = opt.by_survival() ? opt.terrain.view(ctl.clone(), opt.slope) : nullptr;
  const Controller& walker = viewed ? *viewed : ctl;
  AttractorRegistry unused(opt.follow.match_tol());  // followers start on a row's registry
  WorkerLocal<CellFollower> followers(popt, n, [&] {
    return std::make_unique<CellFollower>(model, integrator, walker, opt.slope, opt.follow, unused);
  });
  auto map_row = [&](CellFollower& follower, AttractorRegistry& registry, long row) {
    follower.restart(registry);
    const long first = row * len;
    auto centre = [&](long j) { return opt.grid.centre_point(first + j); };
    auto put = [&](long j, const CellOutcome& o) { m.cells[static_cast<std::size_t>(first + j)] = o; };
    // Cell c walks stream c: its label depends on nothing but its own start and ground.
    if (opt.by_survival())
      follower.survive_all(centre, len, ground, opt.terrain.seed, static_cast<std::uint64_t>(first), put);
    else
      follower.follow_all(centre, len, put);
  };
  auto row_run = [&](CellFollower& follower) {
    return [&](long item, AttractorRegistry& registry) { map_row(follower, registry, todo[static_cast<std::size_t>(item)]); };
  };
  // Another process maps a row against the attractors committed when it is handed out; the rare
  // row that must run again (an earlier row found an attractor meanwhile) runs here.
  std::unique_ptr<CellFollower> rerun_follower;
  RemoteItems remote;
  remote.task = [&](long i) {
    SectionWriter t("BTSK");
    t.pod(static_cast<std::int64_t>(i));
    t.pod(static_cast<std::int64_t>(todo[static_cast<std::size_t>(i)]));
    detail::put(t, discovery.known());
    return section_bytes(t);
  };
  remote.run = [&](const std::string& task, int worker) {
    SectionReader t = read_section_bytes(task, "BTSK");
    const long item = t.pod<std::int64_t>(), row = t.pod<std::int64_t>();
    const std::vector<Attractor> known = detail::get_attractors(t);
    t.finish();
    if (row < 0 || row >= rows) t.corrupt("row out of range");
    CellFollower& follower = followers.get(worker);
    const std::vector<Attractor> found =
        discovery.run_against(item, known, [&](long, AttractorRegistry& registry) { map_row(follower, registry, row); });
    SectionWriter res("BRES");
    res.pod(static_cast<std::int64_t>(item));
    res.pod(static_cast<std::uint64_t>(known.size()));
    detail::put(res, found);
    for (long c = row * len; c < (row + 1) * len; ++c) detail::put(res, m.cells[static_cast<std::size_t>(c)]);
    return section_bytes(res);
  };
  remote.accept = [&](long i, const std::string& result) {
    SectionReader res = read_section_bytes(result, "BRES");
    if (res.pod<std::int64_t>() != i) res.corrupt("the result of another row");
    const auto seen = static_cast<std::size_t>(res.pod<std::uint64_t>());
    std::vector<Attractor> found = detail::get_attractors(res);
    const long row = todo[static_cast<std::size_t>(i)];
    for (long c = row * len; c < (row + 1) * len; ++c) m.cells[static_cast<std::size_t>(c)] = detail::get_cell(res);
    res.finish();
    if (!rerun_follower)
      rerun_follower = std::make_unique<CellFollower>(model, integrator, walker, opt.slope, opt.follow, unused);
    discovery.deliver(i, seen, std::move(found), row_run(*rerun_follower));
  };
  distributed_for(n, popt, opt.distributor, [&](long i, int worker) {
    discovery.process(i, row_run(followers.get(worker)));
  }, remote);
  // Cells of rows not committed (an interrupted run) refer to nothing: labelled unfinished.
  m.mark_unfinished();
  finalize_attractor_ids(m, discovery.attractors());
  return m;
}

double basin_agreement(const BasinMap& a, const BasinMap& b, double tol) {
  if (a.cells.size() != b.cells.size() || a.cells.empty())
    throw std::invalid_argument("basin_agreement: the maps have different grids");
  // Attractor of a -> matching attractor of b (0: none).
  std::vector<int> match(a.attractors.size() + 1, 0);
  for (const Attractor& x : a.attractors)
    for (const Attractor& y : b.attractors)
      if (same_attractor(x, y, tol)) {
        match[static_cast<std::size_t>(x.id)] = y.id;
        break;
      }
  long same = 0;
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    const CellOutcome &x = a.cells[i], &y = b.cells[i];
    if (x.label != y.label) continue;
    if (x.label == CellLabel::converged &&
        !(x.attractor >= 1 && static_cast<std::size_t>(x.attractor) < match.size() &&
          match[static_cast<std::size_t>(x.attractor)] == y.attractor && y.attractor != 0))
      continue;
    ++same;
  }
  return static_cast<double>(same) / static_cast<double>(a.cells.size());
}

nlohmann::json direct_basin_parameters(const WalkerModel& model, const Controller& ctl,
                                       const IntegratorOptions& integrator, const DirectBasinOptions& opt) {
  nlohmann::json j = run_identity(model, ctl, integrator);
  j["method"] = "direct";
  j["slope"] = opt.slope;
  j["grid"] = opt.grid.to_json(model);
  j["follow"] = follow_options_json(opt.follow);
  // Flat: the parameters of before, so the checkpoints made before terrains still resume.
  if (opt.by_survival())
    j["terrain"] = opt.terrain.json();
  return j;
}

}  // namespace saunter::analysis
