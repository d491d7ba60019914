#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/analysis/orbit_diagram.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "saunter/analysis/floquet.hpp"
#include "saunter/control/controller.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/io/csv_writer.hpp"
#include "saunter/io/partial_results.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/parallel.hpp"

namespace saunter::analysis {

namespace fs = std::filesystem;

std::string to_string(OrbitStartMode m) {
  return m == OrbitStartMode::fixed_start ? "fixed_start" : "continue_from_previous";
}

std::string to_string(OrbitRegime r) {
  switch (r) {
    case OrbitRegime::periodic: return "period";
    case OrbitRegime::chaotic: return "chaotic";
    case OrbitRegime::unresolved: return "unresolved";
    case OrbitRegime::fell: return "fell";
  }
  return "unknown";
}

OrbitRegime regime(const SlopeOrbit& o) {
  if (o.fell()) return OrbitRegime::fell;
  if (o.period) return OrbitRegime::periodic;
  // Both conditions: a slowly converging orbit near a bifurcation has few distinct points, and its
  // finite-M Benettin estimate can come out slightly positive.
  const bool many = 2 * static_cast<std::size_t>(o.distinct_points) > o.states.size();
  return many && o.lyapunov > 0.0 ? OrbitRegime::chaotic : OrbitRegime::unresolved;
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
  if (slope_max == slope_min && slope_count != 1)
    throw OptionError("slope_count", std::to_string(slope_count), "must be 1 when {slope_min} == {slope_max}");
  check_range("transient", transient, 0, 100'000'000);
  check_range("record", record, 2, 1'000'000);
  // Every recorded state is kept in memory (72 bytes) and written as one CSV row.
  if (static_cast<double>(slope_count) * static_cast<double>(record) > 5e7)
    throw OptionError("record", std::to_string(record),
                      "with {slope_count} = " + std::to_string(slope_count) +
                          " that is more than 5e7 recorded states (memory and CSV size)");
  if (start.size() == 0) throw OptionError("start", "", "a section state is required");
  if (!start.allFinite()) throw OptionError("start", "", "section state values must be finite");
  check_range("threads", threads, 0, 4096);
  check_range("chunks", chunks, 0, 10'000'000);
  if (!(std::isfinite(cluster_tol) && cluster_tol > 0.0))
    throw OptionError("cluster_tol", format_exact(cluster_tol), "must be finite and > 0");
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
  const long c = chunks > 0 ? chunks : resolve_threads(threads);
  return std::clamp(c, 1L, std::max(1L, slope_count));
}

int OrbitDiagramOptions::resolved_threads() const {
  const long items = mode == OrbitStartMode::continue_from_previous ? resolved_chunks() : slope_count;
  return workers({threads, nullptr}, items);
}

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
  const int n = static_cast<int>(states.size());
  // The smallest p with s[k+p] ~ s[k] along the whole record. Counting clusters instead would
  // call a period-2 orbit still drifting towards its cycle (near a bifurcation) "period 6".
  for (int p = 1; p <= n / 2; ++p) {
    bool repeats = true;
    for (int k = 0; k + p < n && repeats; ++k)
      repeats = (states[static_cast<std::size_t>(k + p)] - states[static_cast<std::size_t>(k)]).cwiseAbs().maxCoeff() <= tol;
    if (repeats) return p;
  }
  return std::nullopt;
}

double benettin_exponent(const std::vector<StateMatrix>& jacobians) {
  if (jacobians.empty()) return NAN;
  const Eigen::Index d = jacobians.front().cols();
  // A fixed generic start vector (no random draw), so the estimate is reproducible.
  Eigen::VectorXd v(d), w(d);
  for (Eigen::Index i = 0; i < d; ++i) v[i] = 1.0 / std::sqrt(static_cast<double>(i + 1));
  v.normalize();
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

SlopeOrbit orbit_at_slope(StepMap& map, const Controller& ctl_proto, long index, double slope,
                          const StateVector& start, const OrbitDiagramOptions& opt) {
  const WalkerModel& m = map.model();
  SlopeOrbit o;
  o.index = index;
  o.slope = slope;
  // A fresh controller per slope: a result must not depend on which slopes a thread did before.
  const std::unique_ptr<Controller> ctl = ctl_proto.clone();
  StateVector x = m.section_to_state(start, slope);
  long k = 0;
  for (; k < opt.transient; ++k) {
    const StepResult r = map.step_from_state(x, slope, *ctl, k);
    if (!r.walked()) {
      o.fall_reason = r.reason, o.fall_step = k + 1, o.fall_step_period = r.duration;
      return o;
    }
    x = r.post_impact;
  }
  o.first_step = k + 1;
  o.states.reserve(static_cast<std::size_t>(opt.record));
  o.step_periods.reserve(static_cast<std::size_t>(opt.record));
  std::vector<StateMatrix> jac;
  bool jac_ok = opt.lyapunov;
  if (opt.lyapunov) jac.reserve(static_cast<std::size_t>(opt.record));
  for (long j = 0; j < opt.record; ++j, ++k) {
    StepResult r;
    const StateVector s = m.state_to_section(x);
    if (jac_ok && !m.invalid_start(s, slope)) {
      // One integration gives the step and its Jacobian, exactly along the recorded orbit.
      StepJacobian J = map.step_with_jacobian(s, slope, *ctl, k);
      r = std::move(J.result);
      if (r.walked()) jac.push_back(J.dP_ds);
    } else {
      jac_ok = false;
      r = map.step_from_state(x, slope, *ctl, k);
    }
    if (!r.walked()) {
      o.fall_reason = r.reason, o.fall_step = k + 1, o.fall_step_period = r.duration;
      break;
    }
    o.states.push_back(r.section);
    o.step_periods.push_back(r.duration);
    x = r.post_impact;
  }
  if (!o.step_periods.empty()) {
    double sum = 0.0;
    for (double t : o.step_periods) sum += t;
    o.mean_step_period = sum / static_cast<double>(o.step_periods.size());
  }
  if (o.fell()) return o;
  o.distinct_points = count_distinct_points(o.states, opt.cluster_tol);
  o.period = orbit_period(o.states, opt.cluster_tol);
  if (jac_ok && static_cast<long>(jac.size()) == opt.record) {
    o.lyapunov_benettin = benettin_exponent(jac);
    // Benettin's finite-M estimate errs by O(1/M) (rotating, non-normal Jacobians make the constant
    // large); a resolved cycle has the exact value from its monodromy matrix.
    o.lyapunov = o.period ? periodic_orbit_exponent(jac, *o.period) : o.lyapunov_benettin;
  }
  return o;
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
    for (long i = 0; i < n; ++i)
      if (pending(i, i + 1)) items.emplace_back(i, i + 1);
  }
  if (items.empty()) return d;

  std::mutex mu;
  const ParallelOptions popt{opt.threads, hooks.stop};
  // A chunk is long: it also ends early between slopes on a stop or when another item threw.
  auto stopped = [&] { return parallel_cancelled() || (hooks.stop && hooks.stop->load()); };
  WorkerLocal<StepMap> maps(popt, static_cast<long>(items.size()),
                            [&] { return std::make_unique<StepMap>(model, integrator); });
  parallel_for(static_cast<long>(items.size()), popt, [&](long w, int worker) {
    StepMap& map = maps.get(worker);
    const auto [first, last] = items[static_cast<std::size_t>(w)];
    const StateVector* seed = nullptr;
    for (long i = first; i < last; ++i) {
      auto& slot = d.slopes[static_cast<std::size_t>(i)];  // only this item touches its slopes
      if (!slot) {
        if (stopped()) return;
        const double slope = opt.slope(i);
        const bool use_seed = cont && seed && !model->invalid_start(*seed, slope);
        slot = orbit_at_slope(map, ctl, i, slope, use_seed ? *seed : opt.start, opt);
        if (hooks.on_slope_done) {
          std::lock_guard<std::mutex> lock(mu);
          hooks.on_slope_done(*slot);
        }
      }
      seed = slot->final_state();
    }
  });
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
  j["record"] = opt.record;
  j["start"] = std::vector<double>(opt.start.data(), opt.start.data() + opt.start.size());
  j["mode"] = to_string(opt.mode);
  j["chunks"] = opt.mode == OrbitStartMode::continue_from_previous ? nlohmann::json(opt.resolved_chunks())
                                                                   : nlohmann::json(nullptr);
  j["lyapunov"] = opt.lyapunov;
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
          o.fell() ? std::string() : std::to_string(o.distinct_points)};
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
  return {"slope", "status", "fall_reason", "fall_step", "period_estimate", "lyapunov", "mean_step_period",
          "distinct_points"};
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
  const long walked = o.fell() ? std::max(0L, o.fall_step - 1 - opt.transient) : opt.record;
  if (static_cast<long>(rows.size()) != walked + (o.fell() ? 1 : 0)) return false;
  for (long j = 0; j < walked; ++j) {
    const OrbitRow& r = rows[static_cast<std::size_t>(j)];
    if (r.fell || r.step != opt.transient + 1 + j) return false;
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
    o.lyapunov_benettin = parse_partial_double(f[8], sp);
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
        if (o.states.empty()) o.first_step = r.step;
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
