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

namespace saunter::analysis {

namespace fs = std::filesystem;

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

// The fixed generic unit direction (1, 1/sqrt 2, 1/sqrt 3, ...): no random draw, so runs repeat.
Eigen::VectorXd generic_direction(Eigen::Index d) {
  Eigen::VectorXd v(d);
  for (Eigen::Index i = 0; i < d; ++i) v[i] = 1.0 / std::sqrt(static_cast<double>(i + 1));
  return v.normalized();
}

// The smallest p <= n/2 with |s[k+p] - s[k]| <= tol for every k, over n states given by `at`.
template <class At>
std::optional<int> repeating_period(int n, const At& at, double tol) {
  // Counting clusters instead would call a period-2 orbit still drifting towards its cycle (near a
  // bifurcation) "period 6". The oldest pairs are compared first: a converging orbit fails there.
  for (int p = 1; p <= n / 2; ++p) {
    bool repeats = true;
    for (int k = 0; k + p < n && repeats; ++k) repeats = (at(k + p) - at(k)).cwiseAbs().maxCoeff() <= tol;
    if (repeats) return p;
  }
  return std::nullopt;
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

int count_distinct_points(const std::vector<StateVector>& states, double tol) {
  std::vector<const StateVector*> centres;
  for (const StateVector& s : states) {
    bool found = false;
    for (const StateVector* c : centres)
      if ((s - *c).cwiseAbs().maxCoeff() <= tol) {
        found = true;
        break;
      }
    if (!found) centres.push_back(&s);
  }
  return static_cast<int>(centres.size());
}

std::optional<int> orbit_period(const std::vector<StateVector>& states, double tol) {
  return repeating_period(
      static_cast<int>(states.size()), [&](int k) -> const StateVector& { return states[static_cast<std::size_t>(k)]; },
      tol);
}

double benettin_exponent(const std::vector<StateMatrix>& jacobians) {
  if (jacobians.empty()) return NAN;
  const Eigen::Index d = jacobians.front().cols();
  // A fixed generic start vector (no random draw), so the estimate is reproducible.
  Eigen::VectorXd v = generic_direction(d), w(d);
  double sum = 0.0;
  for (const StateMatrix& J : jacobians) {
    w.noalias() = J * v;
    v.swap(w);
    const double nv = v.norm();
    if (!(nv > 0.0) || !std::isfinite(nv)) return nv == 0.0 ? -INFINITY : NAN;
    sum += std::log(nv);
    v /= nv;
  }
  return sum / static_cast<double>(jacobians.size());
}

double periodic_orbit_exponent(const std::vector<StateMatrix>& jacobians, int p) {
  const int n = static_cast<int>(jacobians.size());
  if (p < 1 || p > n) return NAN;
  StateMatrix P = jacobians[static_cast<std::size_t>(n - p)];
  for (int k = n - p + 1; k < n; ++k) P = (jacobians[static_cast<std::size_t>(k)] * P).eval();
  if (!P.allFinite()) return NAN;
  return std::log(floquet(P).spectral_radius) / static_cast<double>(p);
}

// ---- Lyapunov blocks ----------------------------------------------------------------------

LyapunovBlocks::LyapunovBlocks(long block) : block_(block) {
  if (block < 1) throw std::invalid_argument("LyapunovBlocks: block must be >= 1");
}

void LyapunovBlocks::add(const StateMatrix& J) {
  if (!ok_) return;
  if (v_.size() == 0) v_ = generic_direction(J.cols()), w_.resize(J.cols());
  w_.noalias() = J * v_;
  v_.swap(w_);
  const double nv = v_.norm();
  if (!(nv > 0.0) || !std::isfinite(nv)) {
    ok_ = false;
    return;
  }
  const double g = std::log(nv);
  v_ /= nv;
  ++steps_;
  total_ += g;
  block_sum_ += g;
  if (++in_block_ == block_) {
    // The first block is the warm-up: the tangent vector is still turning towards the leading
    // direction, which biases its growth.
    if (steps_ > block_) means_.push_back(block_sum_ / static_cast<double>(block_));
    in_block_ = 0;
    block_sum_ = 0.0;
  }
}

double LyapunovBlocks::mean() const {
  if (means_.empty()) return NAN;
  double s = 0.0;
  for (double m : means_) s += m;
  return s / static_cast<double>(means_.size());
}

double LyapunovBlocks::error() const {
  const std::size_t n = means_.size();
  if (n < 2) return NAN;
  const double m = mean();
  double ss = 0.0;
  for (double x : means_) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
}

double LyapunovBlocks::benettin() const { return steps_ > 0 ? total_ / static_cast<double>(steps_) : NAN; }

bool LyapunovBlocks::decided() const {
  return ok_ && (lyapunov_beyond_zero(mean(), error(), blocks(), 1) || lyapunov_beyond_zero(mean(), error(), blocks(), -1));
}

// ---- the period-1 gait over the grid -------------------------------------------------------

namespace {

// The gait's slope tangent ds*/dslope = (I - J)^-1 dP/dslope (zero where I - J is near singular).
StateVector gait_tangent(const FixedPoint& fp) {
  const Eigen::Index d = fp.state.size();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(Eigen::MatrixXd(StateMatrix::Identity(d, d) - fp.jacobian));
  if (!lu.isInvertible() || fp.dslope.size() != d) return StateVector::Zero(d);
  return lu.solve(Eigen::VectorXd(fp.dslope));
}

SlopeGait to_slope_gait(const FixedPoint& fp) {
  SlopeGait g;
  g.status = fp.floquet.stable ? GaitStatus::stable : GaitStatus::unstable;
  g.state = fp.state;
  g.spectral_radius = fp.floquet.spectral_radius;
  return g;
}

}  // namespace

std::vector<SlopeGait> period_one_gaits(StepMap& map, const Controller& ctl_proto, const OrbitDiagramOptions& opt,
                                        const std::atomic<bool>* stop) {
  const long n = opt.slope_count;
  std::vector<SlopeGait> gaits(static_cast<std::size_t>(n));
  if (opt.gait_guess.size() == 0) return gaits;
  for (SlopeGait& g : gaits) g.status = GaitStatus::none;
  const WalkerModel& m = map.model();
  const std::unique_ptr<Controller> ctl = ctl_proto.clone();
  NewtonOptions nopt;
  nopt.period = 1;
  auto newton = [&](const StateVector& guess, double slope) -> std::optional<FixedPoint> {
    if (guess.size() != m.section_dim() || !guess.allFinite() || m.invalid_start(guess, slope)) return std::nullopt;
    FixedPoint fp = find_fixed_point(map, guess, slope, *ctl, nopt);
    if (!fp.converged()) return std::nullopt;
    return fp;
  };
  const std::optional<FixedPoint> seed = newton(opt.gait_guess, opt.gait_slope);
  if (!seed) return gaits;
  // Natural-parameter steps no longer than the grid spacing (the grid's own resolution), halved
  // up to four times where Newton fails, before the branch is declared ended on that side.
  const double spacing = n > 1 ? (opt.slope_max - opt.slope_min) / static_cast<double>(n - 1) : 0.0;
  const double h_max = spacing > 0.0 ? spacing : 0.002;
  auto reach = [&](const FixedPoint& from, double from_slope, double to) -> std::optional<FixedPoint> {
    const long base = std::max(1L, static_cast<long>(std::ceil(std::abs(to - from_slope) / h_max - 1e-9)));
    for (long pieces = base; pieces <= 16 * base; pieces *= 2) {
      std::optional<FixedPoint> cur = from;
      double at = from_slope;
      for (long j = 1; j <= pieces && cur; ++j) {
        const double next = j == pieces ? to : from_slope + (to - from_slope) * static_cast<double>(j) / pieces;
        std::optional<FixedPoint> fp = newton(cur->state + gait_tangent(*cur) * (next - at), next);
        if (!fp) fp = newton(cur->state, next);
        cur = std::move(fp);
        at = next;
      }
      if (cur) return cur;
      if (stop && stop->load()) break;
    }
    return std::nullopt;
  };
  auto sweep = [&](long first, long last, long dir) {
    FixedPoint at = *seed;
    double at_slope = opt.gait_slope;
    for (long i = first; i != last; i += dir) {
      if (stop && stop->load()) return;
      const double s = opt.slope(i);
      std::optional<FixedPoint> fp = s == at_slope ? std::optional<FixedPoint>(at) : reach(at, at_slope, s);
      if (!fp) return;  // the branch ends (a fold, or where the walker falls): none beyond
      gaits[static_cast<std::size_t>(i)] = to_slope_gait(*fp);
      at = std::move(*fp);
      at_slope = s;
    }
  };
  // Up from the first grid slope at or above gait_slope, down from the one below it.
  long split = 0;
  while (split < n && opt.slope(split) < opt.gait_slope) ++split;
  sweep(split, n, 1);
  sweep(split - 1, -1, -1);
  return gaits;
}

StateVector gait_start(const std::vector<SlopeGait>& gaits, long i, const WalkerModel& model,
                       const OrbitDiagramOptions& opt) {
  const double slope = opt.slope(i);
  const std::size_t n = gaits.size();
  const SlopeGait* g = nullptr;
  if (static_cast<std::size_t>(i) < n && gaits[static_cast<std::size_t>(i)].found()) {
    g = &gaits[static_cast<std::size_t>(i)];
  } else {
    double best = INFINITY;
    for (std::size_t j = 0; j < n; ++j)
      if (gaits[j].found() && std::abs(opt.slope(static_cast<long>(j)) - slope) < best)
        best = std::abs(opt.slope(static_cast<long>(j)) - slope), g = &gaits[j];
  }
  if (!g) return opt.start;
  StateVector s = g->state;
  // On an unstable gait the walk would stay for as long as rounding errors take to grow (a
  // multiplier of -1.05 needs some 280 steps to leave 1e-6): start just off it.
  if (g->status == GaitStatus::unstable) s += 1e-4 * generic_direction(s.size());
  return model.invalid_start(s, slope) ? opt.start : s;
}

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

nlohmann::json orbit_diagram_parameters(const WalkerModel& model, const Controller& ctl,
                                        const IntegratorOptions& integrator, const OrbitDiagramOptions& opt) {
  nlohmann::json j = run_identity(model, ctl, integrator);
  j["slope_min"] = opt.slope_min;
  j["slope_max"] = opt.slope_max;
  j["slope_count"] = opt.slope_count;
  j["transient"] = opt.transient;
  j["transient_max"] = opt.transient_max;
  j["record"] = opt.record;
  j["start"] = std::vector<double>(opt.start.data(), opt.start.data() + opt.start.size());
  j["start_on_gait"] = opt.start_on_gait;
  j["gait_guess"] = std::vector<double>(opt.gait_guess.data(), opt.gait_guess.data() + opt.gait_guess.size());
  j["gait_slope"] = opt.gait_guess.size() > 0 ? nlohmann::json(opt.gait_slope) : nlohmann::json(nullptr);
  j["mode"] = to_string(opt.mode);
  j["chunks"] = opt.mode == OrbitStartMode::continue_from_previous ? nlohmann::json(opt.resolved_chunks())
                                                                   : nlohmann::json(nullptr);
  j["lyapunov"] = opt.lyapunov;
  j["lyapunov_steps"] = opt.lyapunov_steps;
  j["cluster_tol"] = opt.cluster_tol;
  return j;
}

// ---- CSV files ------------------------------------------------------------------------------

namespace {

// Empty field for "does not apply" (NaN), otherwise 17 significant digits (round-trips exactly).
std::string field(double v) { return std::isnan(v) ? std::string() : format_exact(v); }

std::vector<std::string> summary_fields(const SlopeOrbit& o) {
  return {format_exact(o.slope),
          o.fell() ? "fell" : "walked",
          std::string(to_string(o.fall_reason)),
          o.fell() ? std::to_string(o.fall_step) : std::string(),
          o.period ? std::to_string(*o.period) : std::string(),
          field(o.lyapunov),
          field(o.mean_step_period),
          o.fell() ? std::string() : std::to_string(o.distinct_points),
          to_string(regime(o)),
          o.recorded() ? std::to_string(o.transient_steps()) : std::string(),
          o.recorded() ? (o.settled ? "true" : "false") : std::string(),
          field(o.lyapunov_error),
          o.lyapunov_steps > 0 ? std::to_string(o.lyapunov_steps) : std::string(),
          to_string(o.gait),
          field(o.gait_spectral_radius)};
}

std::vector<std::vector<std::string>> orbit_rows(const SlopeOrbit& o, int dim) {
  std::vector<std::vector<std::string>> rows;
  for (std::size_t j = 0; j < o.states.size(); ++j) {
    std::vector<std::string> f{format_exact(o.slope), std::to_string(o.first_step + static_cast<long>(j))};
    for (int i = 0; i < dim; ++i) f.push_back(format_exact(o.states[j][i]));
    f.push_back(format_exact(o.step_periods[j]));
    f.emplace_back("walked");
    f.emplace_back("");
    rows.push_back(std::move(f));
  }
  if (o.fell()) {
    std::vector<std::string> f{format_exact(o.slope), std::to_string(o.fall_step)};
    for (int i = 0; i < dim; ++i) f.emplace_back("");
    f.push_back(format_exact(o.fall_step_period));
    f.emplace_back("fell");
    f.emplace_back(to_string(o.fall_reason));
    rows.push_back(std::move(f));
  }
  return rows;
}

void put_row(CsvWriter& csv, const std::vector<std::string>& f) {
  for (const auto& x : f) csv << x;
  csv.end_row();
}

std::vector<std::string> partial_summary_header() {
  std::vector<std::string> h = orbit_summary_header();
  h.emplace_back("lyapunov_benettin");
  return h;
}

long parse_long(const std::string& s, const fs::path& p) {
  const double v = parse_partial_double(s, p);
  if (!(std::isfinite(v) && v == std::floor(v)))
    throw std::invalid_argument("checkpoint file " + p.string() + ": '" + s + "' is not an integer");
  return static_cast<long>(v);
}

// Grid index of a slope read back from a checkpoint (written with 17 digits: exact).
long grid_index(double slope, const OrbitDiagramOptions& opt, const fs::path& p) {
  long i = 0;
  if (opt.slope_count > 1)
    i = std::lround((slope - opt.slope_min) / (opt.slope_max - opt.slope_min) * static_cast<double>(opt.slope_count - 1));
  if (i < 0 || i >= opt.slope_count || opt.slope(i) != slope)
    throw std::invalid_argument("checkpoint file " + p.string() + ": slope " + format_exact(slope) + " is not on this run's grid");
  return i;
}

}  // namespace

std::vector<std::string> orbit_csv_header(const WalkerModel& model) {
  std::vector<std::string> h{"slope", "step"};
  for (const auto& n : model.section_names()) h.push_back(n);
  for (const char* n : {"step_period", "status", "fall_reason"}) h.emplace_back(n);
  return h;
}

std::vector<std::string> orbit_summary_header() {
  // New columns go at the end: scripts and `saunter plot` read the others by name.
  return {"slope",          "status",          "fall_reason", "fall_step",      "period_estimate",
          "lyapunov",       "mean_step_period", "distinct_points", "regime",      "transient_steps",
          "settled",        "lyapunov_error",  "lyapunov_steps", "gait",          "gait_spectral_radius"};
}

void write_orbit_csv(const fs::path& path, const WalkerModel& model, const OrbitDiagram& d) {
  CsvWriter csv(path, orbit_csv_header(model));
  for (const auto& s : d.slopes)
    if (s)
      for (const auto& row : orbit_rows(*s, model.section_dim())) put_row(csv, row);
  csv.commit();
}

void write_orbit_summary_csv(const fs::path& path, const OrbitDiagram& d) {
  CsvWriter csv(path, orbit_summary_header());
  for (const auto& s : d.slopes)
    if (s) put_row(csv, summary_fields(*s));
  csv.commit();
}

// ---- checkpoint ----------------------------------------------------------------------------

namespace {

std::vector<std::string> partial_summary_fields(const SlopeOrbit& o) {
  std::vector<std::string> f = summary_fields(o);
  f.push_back(field(o.lyapunov_benettin));
  return f;
}

GaitStatus parse_gait(const std::string& s, const fs::path& p) {
  for (GaitStatus g : {GaitStatus::not_looked_up, GaitStatus::none, GaitStatus::stable, GaitStatus::unstable})
    if (s == to_string(g)) return g;
  throw std::invalid_argument("checkpoint file " + p.string() + ": '" + s + "' is not a gait status");
}

// One orbit row read back from a checkpoint.
struct OrbitRow {
  long step = 0;
  bool fell = false;
  StateVector state;
  double step_period = 0.0;
  FallReason reason = FallReason::none;
};

// Whether the rows read for a slope are exactly what a finished slope writes.
bool rows_match(const SlopeOrbit& o, const std::vector<OrbitRow>& rows, const OrbitDiagramOptions& opt) {
  long walked = 0;
  if (o.recorded()) walked = o.fell() ? std::clamp(o.fall_step - o.first_step, 0L, opt.record) : opt.record;
  if (static_cast<long>(rows.size()) != walked + (o.fell() ? 1 : 0)) return false;
  for (long j = 0; j < walked; ++j) {
    const OrbitRow& r = rows[static_cast<std::size_t>(j)];
    if (r.fell || r.step != o.first_step + j) return false;
  }
  if (o.fell()) {
    const OrbitRow& r = rows.back();
    if (!r.fell || r.step != o.fall_step || r.reason != o.fall_reason) return false;
  }
  return true;
}

}  // namespace

namespace {

// The two streams of the checkpoint: orbit rows (`out.partial`) and one summary row per finished
// slope (`out.partial.summary`). exists() and remove() need only the names.
std::vector<PartialStream> checkpoint_streams(const WalkerModel* model) {
  return {{"", model ? orbit_csv_header(*model) : std::vector<std::string>{}},
          {"summary", model ? partial_summary_header() : std::vector<std::string>{}}};
}

}  // namespace

fs::path OrbitCheckpoint::orbit_path(const fs::path& out) { return PartialResults::path(out); }
fs::path OrbitCheckpoint::summary_path(const fs::path& out) { return PartialResults::path(out, "summary"); }
fs::path OrbitCheckpoint::meta_path(const fs::path& out) { return PartialResults::meta_path(out); }

bool OrbitCheckpoint::exists(const fs::path& out) { return PartialResults::exists(out, checkpoint_streams(nullptr)); }

void OrbitCheckpoint::remove(const fs::path& out) { PartialResults::remove(out, checkpoint_streams(nullptr)); }

std::vector<SlopeOrbit> OrbitCheckpoint::load(const fs::path& out, const WalkerModel& model,
                                              const OrbitDiagramOptions& opt, const nlohmann::json& parameters) {
  const std::vector<PartialRows> rows = PartialResults::load(out, checkpoint_streams(&model), parameters);
  const fs::path sp = summary_path(out), op = orbit_path(out);

  // Finished slopes: those with a summary row.
  std::map<long, SlopeOrbit> done;
  for (const std::vector<std::string>& f : rows[1]) {
    SlopeOrbit o;
    o.slope = parse_partial_double(f[0], sp);
    o.index = grid_index(o.slope, opt, sp);
    const bool fell = f[1] == "fell";
    if (!fell && f[1] != "walked") continue;
    o.fall_reason = parse_partial_fall_reason(f[2], sp);
    if (fell != o.fell()) continue;
    if (fell) o.fall_step = parse_long(f[3], sp);
    if (!f[4].empty()) o.period = static_cast<int>(parse_long(f[4], sp));
    o.lyapunov = parse_partial_double(f[5], sp);
    o.mean_step_period = parse_partial_double(f[6], sp);
    o.distinct_points = f[7].empty() ? 0 : static_cast<int>(parse_long(f[7], sp));
    if (!f[9].empty()) o.first_step = parse_long(f[9], sp) + 1;
    o.settled = f[10] == "true";
    o.lyapunov_error = parse_partial_double(f[11], sp);
    o.lyapunov_steps = f[12].empty() ? 0 : parse_long(f[12], sp);
    o.gait = parse_gait(f[13], sp);
    o.gait_spectral_radius = parse_partial_double(f[14], sp);
    o.lyapunov_benettin = parse_partial_double(f[15], sp);
    if (f[8] != to_string(regime(o))) continue;  // not a row this version wrote: recompute the slope
    done.emplace(o.index, std::move(o));
  }

  // Their orbit rows.
  const int dim = model.section_dim();
  std::map<long, std::vector<OrbitRow>> by_slope;
  for (const std::vector<std::string>& f : rows[0]) {
    const long idx = grid_index(parse_partial_double(f[0], op), opt, op);
    if (!done.count(idx)) continue;
    OrbitRow r;
    r.step = parse_long(f[1], op);
    const std::string& status = f[static_cast<std::size_t>(dim) + 3];
    r.fell = status == "fell";
    r.step_period = parse_partial_double(f[static_cast<std::size_t>(dim) + 2], op);
    r.reason = parse_partial_fall_reason(f[static_cast<std::size_t>(dim) + 4], op);
    if (!r.fell) {
      r.state.resize(dim);
      for (int i = 0; i < dim; ++i) r.state[i] = parse_partial_double(f[static_cast<std::size_t>(i) + 2], op);
    }
    by_slope[idx].push_back(std::move(r));
  }

  std::vector<SlopeOrbit> out_slopes;
  for (auto& [idx, o] : done) {
    const std::vector<OrbitRow>& rs = by_slope[idx];
    if (!rows_match(o, rs, opt)) continue;
    for (const OrbitRow& r : rs) {
      if (r.fell) {
        o.fall_step_period = r.step_period;
      } else {
        o.states.push_back(r.state);
        o.step_periods.push_back(r.step_period);
      }
    }
    out_slopes.push_back(std::move(o));
  }
  return out_slopes;
}

OrbitCheckpoint::OrbitCheckpoint(const fs::path& out, const WalkerModel& model, const nlohmann::json& meta,
                                 const std::vector<SlopeOrbit>& finished)
    : section_dim_(model.section_dim()) {
  if (!meta.is_object() || !meta.contains("parameters"))
    throw std::logic_error("OrbitCheckpoint: meta must hold the run's parameters");
  std::vector<PartialRows> initial(2);
  for (const SlopeOrbit& o : finished) {
    for (auto& r : orbit_rows(o, section_dim_)) initial[0].push_back(std::move(r));
    initial[1].push_back(partial_summary_fields(o));
  }
  files_ = std::make_unique<PartialResults>(out, checkpoint_streams(&model), meta, initial);
}

OrbitCheckpoint::~OrbitCheckpoint() { close(); }

void OrbitCheckpoint::append(const SlopeOrbit& o) {
  // Orbit rows first: a slope counts as finished only once its summary row follows.
  files_->append(0, orbit_rows(o, section_dim_));
  files_->append(1, {partial_summary_fields(o)});
}

void OrbitCheckpoint::close() {
  if (files_) files_->close();
}

}  // namespace saunter::analysis
