#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/analysis/orbit_diagram.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

#include "saunter/analysis/fixed_point.hpp"
#include "saunter/analysis/floquet.hpp"
#include "saunter/control/controller.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/partial_results.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/util/parallel.hpp"
#include "saunter/util/item_distributor.hpp"
#include "saunter/util/section_bytes.hpp"
#include "detail/item_codec.hpp"
#include "detail/repeating_period.hpp"

namespace saunter::analysis {

namespace fs = std::filesystem;
using detail::repeating_period;

std::string to_string(OrbitStartMode m) {
  return m == OrbitStartMode::fixed_start ? "fixed_start" : "continue_from_previous";
}

std::string to_string(OrbitRegime r) {
  switch (r) {
    case OrbitRegime::periodic: return "period";
    case OrbitRegime::chaotic: return "chaotic";
    case OrbitRegime::unsettled: return "unsettled";
    case OrbitRegime::fell: return "fell";
    case OrbitRegime::missed_gait: return "missed_gait";
  }
  return "unknown";
}

std::string to_string(GaitStatus g) {
  switch (g) {
    case GaitStatus::not_looked_up: return "";
    case GaitStatus::none: return "none";
    case GaitStatus::stable: return "stable";
    case GaitStatus::unstable: return "unstable";
  }
  return "unknown";
}

OrbitRegime regime(const SlopeOrbit& o) {
  if (o.fell()) return o.gait == GaitStatus::stable ? OrbitRegime::missed_gait : OrbitRegime::fell;
  if (o.period) return OrbitRegime::periodic;
  // Chaos only when the exponent is positive beyond its own uncertainty: near a bifurcation a
  // short estimate of a slowly converging orbit comes out slightly positive.
  const long blocks = o.lyapunov_steps / kLyapunovBlock - 1;  // the warm-up block does not count
  return lyapunov_beyond_zero(o.lyapunov, o.lyapunov_error, blocks) ? OrbitRegime::chaotic : OrbitRegime::unsettled;
}

bool lyapunov_beyond_zero(double mean, double error, long blocks, int sign) {
  const double m = sign * mean;
  return blocks >= kLyapunovMinBlocks && m > 0.0 && m > kLyapunovSigmas * error &&
         m * static_cast<double>(blocks * kLyapunovBlock) >= kLyapunovMinEFolds;
}

namespace {

void check_range(const std::string& field, long v, long lo, long hi) {
  if (v < lo || v > hi)
    throw OptionError(field, std::to_string(v), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace

void OrbitDiagramOptions::validate() const {
  require_valid_slope("slope_min", slope_min);
  require_valid_slope("slope_max", slope_max);
  if (slope_max < slope_min)
    throw OptionError("slope_max", format_exact(slope_max),
                      "is below {slope_min} = " + format_exact(slope_min) + "; the slope range must not be inverted");
  check_range("slope_count", slope_count, 1, 10'000'000);
  validate_lanes(lanes);
  if (slope_max == slope_min && slope_count != 1)
    throw OptionError("slope_count", std::to_string(slope_count), "must be 1 when {slope_min} == {slope_max}");
  check_range("transient", transient, 0, 100'000'000);
  check_range("transient_max", transient_max, 0, 100'000'000);
  check_range("record", record, 2, 1'000'000);
  // Every recorded state is kept in memory (72 bytes) and written as one CSV row.
  if (static_cast<double>(slope_count) * static_cast<double>(record) > 5e7)
    throw OptionError("record", std::to_string(record),
                      "with {slope_count} = " + std::to_string(slope_count) +
                          " that is more than 5e7 recorded states (memory and CSV size)");
  if (start.size() == 0) throw OptionError("start", "", "a section state is required");
  if (!start.allFinite()) throw OptionError("start", "", "section state values must be finite");
  check_range("threads", threads, 0, 4096);
  if (chunks == 0)
    throw OptionError("chunks", "0",
                      "must be in [1, 10000000] (0, one chunk per thread, made results depend on the machine)");
  check_range("chunks", chunks, 1, 10'000'000);
  check_range("lyapunov_steps", lyapunov_steps, (kLyapunovMinBlocks + 1) * kLyapunovBlock, 100'000'000);
  if (!(std::isfinite(cluster_tol) && cluster_tol > 0.0))
    throw OptionError("cluster_tol", format_exact(cluster_tol), "must be finite and > 0");
  if (gait_guess.size() > 0) {
    require_valid_slope("gait_slope", gait_slope);
    if (gait_guess.size() != start.size())
      throw OptionError("gait_guess", "", "has " + std::to_string(gait_guess.size()) + " values, {start} has " +
                                              std::to_string(start.size()));
    if (!gait_guess.allFinite()) throw OptionError("gait_guess", "", "section state values must be finite");
  }
}

void OrbitDiagramOptions::validate(const WalkerModel& model) const {
  validate();
  if (start.size() != model.section_dim())
    throw OptionError("start", "", "model " + model.name() + " takes " + std::to_string(model.section_dim()) +
                                       " values, got " + std::to_string(start.size()));
  for (long i = 0; i < slope_count; ++i)
    if (auto why = model.invalid_start(start, slope(i)))
      throw OptionError("start", "", *why + " (at slope " + format_exact(slope(i)) + ")");
}

double OrbitDiagramOptions::slope(long i) const {
  if (slope_count <= 1) return slope_min;
  if (i >= slope_count - 1) return slope_max;
  return slope_min + (slope_max - slope_min) * static_cast<double>(i) / static_cast<double>(slope_count - 1);
}

long OrbitDiagramOptions::resolved_chunks() const {
  if (mode != OrbitStartMode::continue_from_previous) return 0;
  return std::clamp(chunks, 1L, std::max(1L, slope_count));
}

int OrbitDiagramOptions::resolved_threads() const {
  const long items = mode == OrbitStartMode::continue_from_previous ? resolved_chunks() : slope_count;
  return workers({threads, nullptr}, items);
}

long OrbitDiagramOptions::transient_cap() const { return std::max(transient, transient_max); }


// ---- one slope -----------------------------------------------------------------------------

namespace {

// A stable cycle that the walk at section state `s` is within `tol` of.
struct SettledCycle {
  bool settled = false;
  int period = 0;
  double exponent = NAN;  // log(spectral radius of the cycle's monodromy matrix) / period
  long wait = 1;          // if not settled: steps to walk before looking again
};

// The minimal period of an orbit found by Newton (the divisor of its length it repeats with).
int minimal_period(const std::vector<StateVector>& orbit) {
  const int k = static_cast<int>(orbit.size());
  for (int d = 1; d < k; ++d) {
    if (k % d != 0) continue;
    bool repeats = true;
    for (int j = 0; j + d < k && repeats; ++j)
      repeats = (orbit[static_cast<std::size_t>(j + d)] - orbit[static_cast<std::size_t>(j)]).cwiseAbs().maxCoeff() <= 1e-8;
    if (repeats) return d;
  }
  return k;
}

// The recorded states repeating with period p within tol is not enough: an orbit still
// converging onto a period-1 gait whose multiplier is near -1 repeats every 2 steps within tol
// long before it is near the gait. Newton says which cycle it is and how far away: the walk has
// settled when a stable cycle (of a divisor of p, smallest first) lies within tol of it.
SettledCycle confirm_cycle(StepMap& map, const Controller& ctl_proto, const StateVector& s, double slope, int p,
                           double tol, long record) {
  SettledCycle out;
  out.wait = std::max(1L, record / 2);
  // Its own controller: Newton's trial steps must not touch the state of the walk's.
  const std::unique_ptr<Controller> ctl = ctl_proto.clone();
  NewtonOptions nopt;
  // From within the tolerance of a cycle Newton needs two or three iterations; more would only be
  // spent on a cycle far from the walk.
  nopt.max_iterations = 10;
  for (int d = 1; d <= p; ++d) {
    if (p % d != 0) continue;
    nopt.period = d;
    const FixedPoint fp = find_fixed_point(map, s, slope, *ctl, nopt);
    if (!fp.converged() || !fp.floquet.stable) continue;
    double dist = INFINITY;
    for (const StateVector& c : fp.orbit) dist = std::min(dist, (s - c).cwiseAbs().maxCoeff());
    const double rate = std::pow(fp.floquet.spectral_radius, 1.0 / static_cast<double>(d));  // per step
    if (dist <= tol) {
      out.settled = true;
      out.period = minimal_period(fp.orbit);
      out.exponent = std::log(rate);
      return out;
    }
    // An orbit approaching this cycle from `dist` repeats every p steps to about
    // (1 - rate^p) dist; if that is far above tol, the cycle is another one (try the next divisor).
    if ((1.0 - std::pow(rate, p)) * dist > 10.0 * tol) continue;
    // Approaching it: walk as many steps as the slowest multiplier needs to cover the distance.
    if (rate > 0.0 && rate < 1.0) {
      const double need = std::ceil(std::log(tol / dist) / std::log(rate));
      out.wait = static_cast<long>(std::clamp(need, 1.0, 1e8));
    }
    return out;
  }
  return out;
}

}  // namespace

namespace {

// The walk at one slope, one step at a time: the steps come from outside (take()), so that the
// same walk runs alone (orbit_at_slope) or on an ensemble lane (the fixed-start diagram), and
// gives the same orbit either way. The transient walks at least opt.transient steps, then on
// until it has settled on a cycle or reaches the cap; then the record; finish() adds what needs no
// more plain steps (distinct points, the Lyapunov exponent).
class SlopeWalk {
 public:
  SlopeWalk(StepMap& map, const Controller& ctl_proto, long index, double slope, const StateVector& start,
            const OrbitDiagramOptions& opt)
      : map_(map),
        ctl_(ctl_proto.clone()),  // a fresh controller per slope: no result depends on the slopes before
        opt_(opt),
        window_(static_cast<int>(std::min<long>(opt.record, 1'000'000))),
        ring_(static_cast<std::size_t>(window_)),
        cap_(opt.transient_cap()),
        next_check_(opt.transient) {
    o_.index = index;
    o_.slope = slope;
    x_ = map.model().section_to_state(start, slope);
    push(start);
    if (transient_over()) begin_record();
  }

  bool wants_step() const { return phase_ != Phase::done; }
  /// The slope's own controller, for the ensemble lane that walks it.
  Controller* controller() { return ctl_.get(); }

  /// Every step it wants, taken here one after another.
  void walk_alone() {
    while (wants_step()) take(map_.step_from_state(x_, o_.slope, *ctl_, k_));
  }

  /// The next step, from the post-impact state of the last (as StepMap::step_from_state gives it).
  void take(const StepResult& r) {
    if (!r.walked()) {
      o_.fall_reason = r.reason, o_.fall_step = k_ + 1, o_.fall_step_period = r.duration;
      if (phase_ == Phase::transient) fell_early_ = true;
      phase_ = Phase::done;
      return;
    }
    x_ = r.post_impact;
    if (phase_ == Phase::transient) {
      push(r.section);
      ++k_;
      if (transient_over()) begin_record();
      return;
    }
    o_.states.push_back(r.section);
    o_.step_periods.push_back(r.duration);
    ++k_;
    if (static_cast<long>(o_.states.size()) >= opt_.record) phase_ = Phase::done;
  }

  /// The slope's orbit, once no more steps are wanted.
  SlopeOrbit finish() {
    if (fell_early_) return std::move(o_);
    if (!o_.step_periods.empty()) {
      double sum = 0.0;
      for (double t : o_.step_periods) sum += t;
      o_.mean_step_period = sum / static_cast<double>(o_.step_periods.size());
    }
    if (o_.fell()) return std::move(o_);
    o_.distinct_points = count_distinct_points(o_.states, opt_.cluster_tol);
    if (o_.settled) {
      o_.period = cycle_.period;
      if (opt_.lyapunov) o_.lyapunov = cycle_.exponent;  // exact: the cycle's own monodromy matrix
      return std::move(o_);
    }
    if (!opt_.lyapunov) return std::move(o_);
    // Not settled: the exponent from blocks of Jacobians along the walk that follows the record,
    // until its sign is known beyond its uncertainty or the step budget is spent.
    const WalkerModel& m = map_.model();
    const double slope = o_.slope;
    LyapunovBlocks est;
    while (est.steps() < opt_.lyapunov_steps && !est.decided() && est.ok()) {
      const StateVector s = m.state_to_section(x_);
      if (m.invalid_start(s, slope)) break;
      StepJacobian J = map_.step_with_jacobian(s, slope, *ctl_, k_);
      if (!J.result.walked()) {
        o_.fall_reason = J.result.reason, o_.fall_step = k_ + 1, o_.fall_step_period = J.result.duration;
        return std::move(o_);
      }
      est.add(J.dP_ds);
      x_ = J.result.post_impact;
      ++k_;
    }
    o_.lyapunov_steps = est.steps();
    o_.lyapunov_benettin = est.benettin();
    if (est.ok()) {
      o_.lyapunov = est.mean();
      o_.lyapunov_error = est.error();
    }
    return std::move(o_);
  }

 private:
  enum class Phase { transient, record, done };

  // The last `record` section states (the start included) in a ring, for the cheap repetition test.
  void push(const StateVector& s) { ring_[static_cast<std::size_t>(seen_++ % window_)] = s; }
  const StateVector& ring_at(int k) const {  // k-th oldest of the states in the ring
    const long n = std::min<long>(seen_, window_);
    return ring_[static_cast<std::size_t>((seen_ - n + k) % window_)];
  }
  // Before each transient step: whether the transient has ended (settled, or the cap reached).
  bool transient_over() {
    if (k_ >= next_check_) {
      // The test costs up to window/2 comparisons when nothing repeats: with long records, look
      // every window/64 steps (a delay small against the window itself).
      next_check_ = k_ + std::max(1, window_ / 64);
      const int n = static_cast<int>(std::min<long>(seen_, window_));
      if (const std::optional<int> p = repeating_period(n, [this](int k) -> const StateVector& { return ring_at(k); },
                                                        opt_.cluster_tol)) {
        cycle_ = confirm_cycle(map_, *ctl_, ring_at(n - 1), o_.slope, *p, opt_.cluster_tol, opt_.record);
        if (cycle_.settled) return true;
        next_check_ = k_ + cycle_.wait;
      }
      next_check_ = std::min(next_check_, std::max(cap_, k_ + 1));  // the cap is always looked at
    }
    return k_ >= cap_;
  }
  void begin_record() {
    o_.settled = cycle_.settled;
    o_.first_step = k_ + 1;
    o_.states.reserve(static_cast<std::size_t>(opt_.record));
    o_.step_periods.reserve(static_cast<std::size_t>(opt_.record));
    phase_ = Phase::record;
  }

  StepMap& map_;
  std::unique_ptr<Controller> ctl_;
  const OrbitDiagramOptions& opt_;
  SlopeOrbit o_;
  int window_;
  std::vector<StateVector> ring_;
  long seen_ = 0;  // states pushed into the ring
  long cap_, k_ = 0, next_check_;
  SettledCycle cycle_;
  StateVector x_;
  Phase phase_ = Phase::transient;
  bool fell_early_ = false;  // fell in the transient: the orbit is the fall alone
};

}  // namespace

SlopeOrbit orbit_at_slope(StepMap& map, const Controller& ctl_proto, long index, double slope,
                          const StateVector& start, const OrbitDiagramOptions& opt) {
  SlopeWalk w(map, ctl_proto, index, slope, start, opt);
  w.walk_alone();
  return w.finish();
}

int OrbitDiagramOptions::resolved_lanes(const WalkerModel& model, const Controller& ctl,
                                        const IntegratorOptions& integrator) const {
  const int l = resolve_lanes(lanes);
  return mode == OrbitStartMode::fixed_start && EnsembleStepMap::supports(model, ctl, integrator, l) ? l : 1;
}

long OrbitDiagram::finished() const {
  return static_cast<long>(std::count_if(slopes.begin(), slopes.end(), [](const auto& s) { return s.has_value(); }));
}

OrbitDiagram orbit_diagram(const ModelPtr& model, const IntegratorOptions& integrator, const Controller& ctl,
                           const OrbitDiagramOptions& opt, std::vector<SlopeOrbit> previous,
                           const OrbitDiagramHooks& hooks) {
  if (!model) throw std::invalid_argument("model: none given");
  opt.validate(*model);
  const long n = opt.slope_count;

  OrbitDiagram d;
  d.slopes.resize(static_cast<std::size_t>(n));
  for (SlopeOrbit& p : previous) {
    if (p.index < 0 || p.index >= n || p.slope != opt.slope(p.index))
      throw std::invalid_argument("previous results: slope " + format_exact(p.slope) + " is not on this slope grid");
    auto& slot = d.slopes[static_cast<std::size_t>(p.index)];
    if (!slot) slot = std::move(p);
  }

  // Work items: single slopes (fixed start) or contiguous chunks walked in order (continuation).
  const bool cont = opt.mode == OrbitStartMode::continue_from_previous;
  const int lanes = opt.resolved_lanes(*model, ctl, integrator);
  std::vector<std::pair<long, long>> items;
  auto pending = [&](long b, long e) {
    for (long i = b; i < e; ++i)
      if (!d.slopes[static_cast<std::size_t>(i)]) return true;
    return false;
  };
  if (cont) {
    const long c = opt.resolved_chunks();
    for (long j = 0; j < c; ++j) {
      const long b = j * n / c, e = (j + 1) * n / c;
      if (b < e && pending(b, e)) items.emplace_back(b, e);
    }
  } else {
    // Single slopes; on ensemble lanes, four slopes per lane, fewer where the grid would leave
    // threads without an item (the orbits do not depend on how the slopes are grouped).
    const long per = lane_block(n, resolve_threads(opt.threads), lanes);
    for (long b = 0; b < n; b += per)
      if (pending(b, std::min(n, b + per))) items.emplace_back(b, std::min(n, b + per));
  }

  // The gaits first, on one thread: a continuation is sequential, and it costs a few Newton
  // solves per slope against hundreds of steps per slope for the diagram.
  {
    StepMap map(model, integrator);
    d.gaits = period_one_gaits(map, ctl, opt, hooks.stop);
  }
  auto start_of = [&](long i) {
    return opt.start_on_gait ? gait_start(d.gaits, i, *model, opt) : opt.start;
  };

  std::mutex mu;
  const ParallelOptions popt{opt.threads, hooks.stop};
  // A chunk is long: it also ends early between slopes on a stop or when another item threw.
  auto stopped = [&] { return parallel_cancelled() || (hooks.stop && hooks.stop->load()); };
  WorkerLocal<StepMap> maps(popt, static_cast<long>(items.size()),
                            [&] { return std::make_unique<StepMap>(model, integrator); });
  // What the diagram knows of the slope's period-1 gait goes with its orbit.
  auto with_gait = [&](SlopeOrbit o) {
    const SlopeGait& g = d.gaits[static_cast<std::size_t>(o.index)];
    o.gait = g.status;
    o.gait_spectral_radius = g.spectral_radius;
    return o;
  };
  // Fixed starts on ensemble lanes: each lane walks one slope's SlopeWalk, and takes the next
  // slope of its item when that one is done.
  const bool on_lanes = lanes > 1;
  WorkerLocal<EnsembleStepMap> ensembles(popt, on_lanes ? static_cast<long>(items.size()) : 0, [&] {
    return std::make_unique<EnsembleStepMap>(model, integrator, lanes, !ctl.is_passive());
  });
  auto walk_lanes = [&](StepMap& map, EnsembleStepMap& ens, long first, long last,
                        const std::function<const SlopeOrbit*(long)>& done, const std::function<void(SlopeOrbit&&)>& put) {
    std::vector<std::unique_ptr<SlopeWalk>> walks(static_cast<std::size_t>(last - first));
    std::vector<long> at(static_cast<std::size_t>(ens.lanes()), -1);  // the slope each lane walks
    long next = first;
    ens.run(
        [&](int lane) -> std::optional<LaneStart> {
          for (; next < last; ++next) {
            if (done(next)) continue;
            if (stopped()) return std::nullopt;
            const long i = next;
            const double slope = opt.slope(i);
            const StateVector start = start_of(i);
            auto& w = walks[static_cast<std::size_t>(i - first)];
            w = std::make_unique<SlopeWalk>(map, ctl, i, slope, start, opt);
            // A walk that wants no step, or whose start a lane would refuse, is walked here.
            if (!w->wants_step() || model->invalid_start(start, slope)) {
              w->walk_alone();
              continue;
            }
            at[static_cast<std::size_t>(lane)] = i;
            ++next;
            return LaneStart{start, slope, w->controller()};
          }
          return std::nullopt;
        },
        [&](int lane, const StepResult& r) {
          SlopeWalk& w = *walks[static_cast<std::size_t>(at[static_cast<std::size_t>(lane)] - first)];
          w.take(r);
          return w.wants_step();
        },
        /*from_post_impact=*/true);
    for (auto& w : walks)
      if (w && !w->wants_step()) put(with_gait(w->finish()));
  };
  // Walks slopes [first, last) into `put` (from `seed` in continue mode); `done(i)` tells the
  // slopes finished before, which are only looked at for the seed of the next.
  auto walk = [&](StepMap& map, int worker, long first, long last, std::optional<StateVector> seed,
                  const std::function<const SlopeOrbit*(long)>& done, const std::function<void(SlopeOrbit&&)>& put) {
    if (on_lanes) {
      walk_lanes(map, ensembles.get(worker), first, last, done, put);
      return;
    }
    for (long i = first; i < last; ++i) {
      if (const SlopeOrbit* prev = done(i)) {
        seed = prev->final_state() ? std::optional<StateVector>(*prev->final_state()) : std::nullopt;
        continue;
      }
      if (stopped()) return;
      const double slope = opt.slope(i);
      const bool use_seed = cont && seed && !model->invalid_start(*seed, slope);
      SlopeOrbit o = with_gait(orbit_at_slope(map, ctl, i, slope, use_seed ? *seed : start_of(i), opt));
      seed = o.final_state() ? std::optional<StateVector>(*o.final_state()) : std::nullopt;
      put(std::move(o));
    }
  };
  auto finished = [&](long i) -> const SlopeOrbit* {
    const auto& slot = d.slopes[static_cast<std::size_t>(i)];  // only the item of slope i touches it
    return slot ? &*slot : nullptr;
  };
  auto commit = [&](SlopeOrbit&& o) {
    auto& slot = d.slopes[static_cast<std::size_t>(o.index)];
    if (slot) return;  // a chunk another process walked from its start again
    slot = std::move(o);
    if (hooks.on_slope_done) {
      std::lock_guard<std::mutex> lock(mu);
      hooks.on_slope_done(*slot);
    }
  };
  RemoteItems remote;
  // Another process walks a chunk from its first unfinished slope with the seed that slope has here.
  remote.task = [&](long w) {
    auto [first, last] = items[static_cast<std::size_t>(w)];
    std::optional<StateVector> seed;
    for (; first < last && finished(first); ++first)
      seed = finished(first)->final_state() ? std::optional<StateVector>(*finished(first)->final_state()) : std::nullopt;
    SectionWriter t("OTSK");
    t.pod(static_cast<std::int64_t>(first));
    t.pod(static_cast<std::int64_t>(last));
    t.flag(seed.has_value());
    if (seed) detail::put(t, *seed);
    return section_bytes(t);
  };
  remote.run = [&](const std::string& task, int worker) {
    SectionReader t = read_section_bytes(task, "OTSK");
    const long first = t.pod<std::int64_t>(), last = t.pod<std::int64_t>();
    std::optional<StateVector> seed;
    if (t.flag()) seed = detail::get_state(t);
    t.finish();
    if (first < 0 || last > n || first > last) t.corrupt("slopes out of range");
    std::vector<SlopeOrbit> out;
    walk(maps.get(worker), worker, first, last, seed, [](long) { return nullptr; },
         [&](SlopeOrbit&& o) { out.push_back(std::move(o)); });
    SectionWriter res("ORES");
    res.pod(static_cast<std::uint64_t>(out.size()));
    for (const SlopeOrbit& o : out) detail::put(res, o);
    return section_bytes(res);
  };
  remote.accept = [&](long, const std::string& result) {
    SectionReader res = read_section_bytes(result, "ORES");
    for (auto k = res.count(8); k > 0; --k) {
      SlopeOrbit o = detail::get_orbit(res);
      if (o.index < 0 || o.index >= n || o.slope != opt.slope(o.index)) res.corrupt("a slope not on this grid");
      commit(std::move(o));
    }
    res.finish();
  };
  distributed_for(static_cast<long>(items.size()), popt, opt.distributor, [&](long w, int worker) {
    const auto [first, last] = items[static_cast<std::size_t>(w)];
    walk(maps.get(worker), worker, first, last, std::nullopt, finished, commit);
  }, remote);
  return d;
}

std::vector<RegimeRange> regime_ranges(const OrbitDiagram& d) {
  std::vector<RegimeRange> out;
  bool gap = true;
  for (const auto& s : d.slopes) {
    if (!s) {
      gap = true;
      continue;
    }
    const OrbitRegime r = regime(*s);
    const int p = r == OrbitRegime::periodic ? *s->period : 0;
    if (!gap && !out.empty() && out.back().regime == r && out.back().period == p) {
      out.back().slope_to = s->slope;
      ++out.back().count;
    } else {
      out.push_back({r, p, s->slope, s->slope, 1});
    }
    gap = false;
  }
  return out;
}

}  // namespace saunter::analysis
