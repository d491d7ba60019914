#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "saunter/analysis/orbit_diagram.hpp"
#include "saunter/io/partial_results.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/format.hpp"

// The orbit diagram's checkpoint: the orbit rows and summary rows of the finished slopes, read
// back only where they are exactly what a finished slope writes; and the run's identity it is
// resumed by (orbit_diagram_parameters). The result CSVs are the application layer's
// (app/src/orbit_tables.cpp); the checkpoint keeps its own format.
namespace saunter::analysis {

namespace fs = std::filesystem;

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

namespace {

// ---- the rows of the two streams ------------------------------------------------------------

// Orbit rows: slope, step, <section names>, step_period, status, fall_reason.
std::vector<std::string> orbit_header(const WalkerModel& model) {
  std::vector<std::string> h{"slope", "step"};
  for (const auto& n : model.section_names()) h.push_back(n);
  for (const char* n : {"step_period", "status", "fall_reason"}) h.emplace_back(n);
  return h;
}

// Summary rows: the summary CSV's columns, then lyapunov_benettin (which the CSV does not hold).
std::vector<std::string> partial_summary_header() {
  return {"slope",          "status",          "fall_reason", "fall_step",      "period_estimate",
          "lyapunov",       "mean_step_period", "distinct_points", "regime",      "transient_steps",
          "settled",        "lyapunov_error",  "lyapunov_steps", "gait",          "gait_spectral_radius",
          "lyapunov_benettin"};
}

// Empty field for "does not apply" (NaN), otherwise 17 significant digits (round-trips exactly).
std::string orbit_field(double v) { return std::isnan(v) ? std::string() : format_exact(v); }

// A slope's summary row (partial_summary_header()).
std::vector<std::string> partial_summary_fields(const SlopeOrbit& o) {
  return {format_exact(o.slope),
          o.fell() ? "fell" : "walked",
          std::string(to_string(o.fall_reason)),
          o.fell() ? std::to_string(o.fall_step) : std::string(),
          o.period ? std::to_string(*o.period) : std::string(),
          orbit_field(o.lyapunov),
          orbit_field(o.mean_step_period),
          o.fell() ? std::string() : std::to_string(o.distinct_points),
          to_string(regime(o)),
          o.recorded() ? std::to_string(o.transient_steps()) : std::string(),
          o.recorded() ? (o.settled ? "true" : "false") : std::string(),
          orbit_field(o.lyapunov_error),
          o.lyapunov_steps > 0 ? std::to_string(o.lyapunov_steps) : std::string(),
          to_string(o.gait),
          orbit_field(o.gait_spectral_radius),
          orbit_field(o.lyapunov_benettin)};
}

// A slope's orbit rows (orbit_header()): one per recorded step, and the fall.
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

// ---- reading them back ----------------------------------------------------------------------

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

// The two streams of the checkpoint: orbit rows (`out.partial`) and one summary row per finished
// slope (`out.partial.summary`). exists() and remove() need only the names.
std::vector<PartialStream> checkpoint_streams(const WalkerModel* model) {
  return {{"", model ? orbit_header(*model) : std::vector<std::string>{}},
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
