#include "saunter/app/bifurcation_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <iomanip>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>

#include "detail/vocabulary.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/progress_sink.hpp"
#include "saunter/app/resumable_run.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {
namespace {

using analysis::OrbitCheckpoint;
using analysis::OrbitRegime;

std::string regime_label(const analysis::RegimeRange& r) {
  switch (r.regime) {
    case OrbitRegime::periodic: return "period " + std::to_string(r.period);
    case OrbitRegime::fell: return "fell (no stable period-1 gait)";
    case OrbitRegime::missed_gait: return "fell (period-1 gait missed)";
    default: return to_string(r.regime);
  }
}

std::string regime_key(const analysis::RegimeRange& r) {
  return r.regime == OrbitRegime::periodic ? "period_" + std::to_string(r.period) : to_string(r.regime);
}

// The diagram's options from the job's: the start, the gait falls are told apart by, the mode.
void set_diagram_options(BifurcationResult& r, const BifurcationOptions& o, const RunContext& ctx) {
  analysis::OrbitDiagramOptions& opt = r.diagram;
  opt = o.diagram;
  opt.start = r.start.section;
  // Falls are told apart by the model's period-1 gait, continued over the grid from its default
  // start; without --init that gait is also where each slope (or continuation) starts.
  r.gait_source = default_start(*r.model);
  opt.gait_guess = r.gait_source.section;
  opt.gait_slope = r.gait_source.slope;
  opt.start_on_gait = o.init == "default";
  if (opt.start_on_gait)
    r.start.source = "the period-1 gait of each slope, continued from " + r.gait_source.source;
  opt.mode = parse_orbit_mode(o.mode);
  opt.threads = ctx.threads;
  opt.distributor = ctx.distributor;
  opt.validate(*r.model);
}

// The output paths, and the memory and disk the recorded states take.
void check_outputs(BifurcationResult& r, const BifurcationOptions& o, const RunContext& ctx) {
  const analysis::OrbitDiagramOptions& opt = r.diagram;
  const std::vector<RunInput> inputs = run_inputs(bifurcation_options_spec(), o);
  check_output("out", o.out, inputs);
  if (ctx.writes()) r.lock_output("out", o.out);
  if (!o.summary.empty()) {
    check_output("summary", o.summary, inputs);
    check_distinct_outputs("out", o.out, "summary", o.summary);
    if (ctx.writes()) r.lock_output("summary", o.summary);
  }
  const double states = static_cast<double>(opt.slope_count) * static_cast<double>(opt.record);
  const std::string n = std::to_string(opt.slope_count);
  require_memory("slope_count", n, states * (sizeof(StateVector) + 24.0) + 400.0 * opt.slope_count,
                 "the recorded states");
  require_disk("slope_count", n, o.out, states * 25.0 * (r.model->section_dim() + 4), "the orbit CSV");
}

nlohmann::json orbit_metadata(const BifurcationResult& r, const Controller& ctl, const IntegratorOptions& iopt,
                              const RunContext& ctx) {
  const analysis::OrbitDiagramOptions& opt = r.diagram;
  nlohmann::json meta = make_run_metadata(ctx.command_line, *r.model, ctl, iopt, std::nullopt);
  meta["command"] = "bifurcation";
  meta["slope_min"] = opt.slope_min;
  meta["slope_max"] = opt.slope_max;
  meta["slope_count"] = opt.slope_count;
  meta["transient"] = opt.transient;
  meta["transient_max"] = opt.transient_max;
  meta["record"] = opt.record;
  meta["mode"] = to_string(opt.mode);
  meta["chunks"] = r.parameters["chunks"];
  meta["threads"] = opt.resolved_threads();
  // Lanes round differently from one walker at a time (about 1e-13): the file says which ran.
  meta["lanes"] = opt.resolved_lanes(*r.model, ctl, iopt);
  if (ctx.distributor) meta["ranks"] = ctx.distributor->processes();
  meta["lyapunov"] = opt.lyapunov;
  meta["lyapunov_steps"] = opt.lyapunov_steps;
  meta["cluster_tol"] = opt.cluster_tol;
  meta["initial_section"] = detail::to_vector(opt.start);
  meta["initial_section_names"] = r.model->section_names();
  meta["initial_source"] = r.start.source;
  meta["start_on_gait"] = opt.start_on_gait;
  meta["gait_guess"] = detail::to_vector(opt.gait_guess);
  meta["gait_slope"] = opt.gait_slope;
  meta["gait_source"] = r.gait_source.source;
  meta["resumed_slopes"] = r.resumed_slopes;
  return meta;
}

// Walks the slopes not finished before, each appended to the checkpoint as it finishes.
void walk_diagram(BifurcationResult& r, const Controller& ctl, const IntegratorOptions& iopt, const RunContext& ctx,
                  const ResumableRun& run, std::vector<analysis::SlopeOrbit> finished) {
  std::optional<OrbitCheckpoint> checkpoint;
  if (ctx.writes()) checkpoint.emplace(r.options.out, *r.model, run.description(r.parameters), finished);
  ScopedProgress progress(ctx.progress, r.diagram.slope_count, "slopes", r.resumed_slopes);
  analysis::OrbitDiagramHooks hooks;
  hooks.stop = ctx.stop;
  hooks.on_slope_done = [&](const analysis::SlopeOrbit& s) {
    if (checkpoint) checkpoint->append(s);
    progress.advance();
  };
  r.orbits = analysis::orbit_diagram(r.model, iopt, ctl, r.diagram, std::move(finished), hooks);
}

}  // namespace

analysis::OrbitStartMode parse_orbit_mode(const std::string& m) {
  if (m == "fixed" || m == "fixed_start") return analysis::OrbitStartMode::fixed_start;
  if (m == "continue" || m == "continue_from_previous") return analysis::OrbitStartMode::continue_from_previous;
  throw OptionError("mode", m,
                    "must be fixed (every slope from the start) or continue (each slope from the previous slope's "
                    "final state)");
}

const OptionSpec<BifurcationOptions>& bifurcation_options_spec() {
  static const OptionSpec<BifurcationOptions> spec = [] {
    using O = BifurcationOptions;
    using D = analysis::OrbitDiagramOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    const auto diagram = [](O& o) -> D& { return o.diagram; };
    // The diagram's ranges are checked by OrbitDiagramOptions::validate (it needs the model).
    s.add_ref("slope_min", [=](O& o) -> double& { return diagram(o).slope_min; }, "smallest slope").in_unit("rad").needed();
    s.add_ref("slope_max", [=](O& o) -> double& { return diagram(o).slope_max; }, "largest slope").in_unit("rad").needed();
    s.add_ref("slopes", [=](O& o) -> long& { return diagram(o).slope_count; },
              "number of evenly spaced slopes, both ends included")
        .also("slope_count")
        .needed();
    s.add_ref("transient", [=](O& o) -> long& { return diagram(o).transient; },
              "steps dropped at least at each slope; the walk goes on until it settles on a cycle, up to "
              "{transient_max}");
    s.add_ref("transient_max", [=](O& o) -> long& { return diagram(o).transient_max; },
              "most steps dropped before the record (at most {transient}: a fixed transient)");
    s.add_ref("record", [=](O& o) -> long& { return diagram(o).record; }, "steps recorded after the transient (M)");
    s.add("init", &O::init,
          "start: default (each slope's period-1 gait, continued from the model's default start) | a | b (seed "
          "Table 3) | v1,v2,... (section state)")
        .also("start");
    s.add("mode", &O::mode, "fixed (every slope from the start) | continue (from the previous slope)")
        .one_of({"fixed", "continue", "fixed_start", "continue_from_previous"})
        .refused_as("must be fixed (every slope from the start) or continue (each slope from the previous slope's "
                    "final state)");
    s.add_ref("lanes", [=](O& o) -> int& { return diagram(o).lanes; },
              "fixed mode: slopes walked together on SIMD lanes (0: auto; 1: one at a time, the scalar reference; "
              "passive arc-foot walkers only; the orbits are the same either way)");
    s.add_ref("chunks", [=](O& o) -> long& { return diagram(o).chunks; },
              "continue mode: contiguous slope chunks walked in parallel, each from its first slope's start");
    s.add_access<bool>(
        "no_lyapunov", [](const O& o) { return !o.diagram.lyapunov; }, [](O& o, bool v) { o.diagram.lyapunov = !v; },
        "skip the Lyapunov exponent");
    s.add_ref("lyapunov_steps", [=](O& o) -> long& { return diagram(o).lyapunov_steps; },
              "orbits that did not settle: most steps with Jacobians for the exponent and its uncertainty");
    s.add_ref("cluster_tol", [=](O& o) -> double& { return diagram(o).cluster_tol; },
              "max-norm distance below which two section states count as one point, and within which of a stable "
              "cycle an orbit has settled");
    s.add("controller", &O::controller, controller_help()).as(OptionRole::controller);
    s.add("out", &O::out, "orbit CSV (one row per recorded step)").as(OptionRole::output);
    s.add("summary", &O::summary, "per-slope summary CSV");
    return s;
  }();
  return spec;
}

void BifurcationOptions::validate() const { bifurcation_options_spec().check(*this); }

BifurcationResult run_bifurcation(const BifurcationOptions& o, const RunContext& ctx) {
  // Every input is checked before anything runs or is written.
  o.validate();
  BifurcationResult r;
  r.options = o;
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  r.start = resolve_start(o.init, std::nullopt, *r.model, false);
  const auto ctl = analysis::make_closed_loop(o.controller, r.model, iopt, std::nullopt);
  r.controller = ctl->name();
  set_diagram_options(r, o, ctx);
  check_outputs(r, o, ctx);
  r.parameters = analysis::orbit_diagram_parameters(*r.model, *ctl, iopt, r.diagram);
  // Only the process that writes keeps (and reads) the checkpoint; the others run what it sends.
  const ResumableRun run(ctx, "out", o.out, OrbitCheckpoint::orbit_path(o.out),
                         ctx.writes() ? OrbitCheckpoint::exists(o.out) : ctx.resume);
  std::vector<analysis::SlopeOrbit> finished;
  if (run.resuming() && ctx.writes()) finished = OrbitCheckpoint::load(o.out, *r.model, r.diagram, r.parameters);
  r.resumed_slopes = static_cast<long>(finished.size());
  r.meta = orbit_metadata(r, *ctl, iopt, ctx);
  walk_diagram(r, *ctl, iopt, ctx, run, std::move(finished));
  if (!r.orbits.complete())
    r.interrupted_note = run.interruption(std::to_string(r.orbits.finished()) + " of " +
                                          std::to_string(r.diagram.slope_count) + " slopes finished");
  return r;
}

void BifurcationResult::write_files() const {
  if (!complete()) return;
  const ResultTable points = orbit_points_table(*model, orbits);
  if (options.summary.empty()) {
    points.write_csv(options.out);
  } else {
    const ResultTable summary = orbit_summary_table(orbits);
    ResultTable::write_csvs({{&points, options.out}, {&summary, options.summary}});
  }
  write_metadata_beside(options.out, meta, "orbit_diagram");
  if (!options.summary.empty()) write_metadata_beside(options.summary, meta, "orbit_summary");
  OutputSet::after_commit([this] { OrbitCheckpoint::remove(options.out); });
}

nlohmann::json BifurcationResult::json() const {
  const std::vector<analysis::RegimeRange> ranges = analysis::regime_ranges(orbits);
  std::map<std::string, long> counts;
  for (const auto& x : ranges) counts[regime_key(x)] += x.count;
  const analysis::OrbitDiagramOptions& opt = diagram;
  nlohmann::json j;
  j["model"] = model->name();
  j["controller"] = controller;
  j["slope_min"] = opt.slope_min;
  j["slope_max"] = opt.slope_max;
  j["slopes"] = opt.slope_count;
  j["transient"] = opt.transient;
  j["transient_max"] = opt.transient_max;
  j["record"] = opt.record;
  j["mode"] = to_string(opt.mode);
  j["chunks"] = parameters["chunks"];
  j["threads"] = opt.resolved_threads();
  j["lyapunov"] = opt.lyapunov;
  j["lyapunov_steps"] = opt.lyapunov_steps;
  j["start"] = detail::section_json(opt.start, model->section_names());
  j["start_source"] = start.source;
  j["start_on_gait"] = opt.start_on_gait;
  j["gait_source"] = gait_source.source;
  j["gait_slope"] = gait_source.slope;
  j["resumed_slopes"] = resumed_slopes;
  j["counts"] = counts;
  nlohmann::json jr = nlohmann::json::array();
  for (const auto& x : ranges)
    jr.push_back({{"regime", to_string(x.regime)},
                  {"period", x.regime == OrbitRegime::periodic ? nlohmann::json(x.period) : nlohmann::json(nullptr)},
                  {"slope_from", x.slope_from},
                  {"slope_to", x.slope_to},
                  {"slopes", x.count}});
  j["ranges"] = jr;
  j["out"] = options.out;
  j["summary"] = options.summary.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.summary);
  return j;
}

void BifurcationResult::report(std::ostream& os) const {
  const analysis::OrbitDiagramOptions& opt = diagram;
  const std::vector<analysis::RegimeRange> ranges = analysis::regime_ranges(orbits);
  std::map<std::string, long> counts;
  for (const auto& x : ranges) counts[regime_key(x)] += x.count;
  os << "model " << model->name() << ", controller " << controller << ", " << opt.slope_count << " slopes in ["
     << opt.slope_min << ", " << opt.slope_max << "] rad, " << opt.transient;
  if (opt.transient_cap() > opt.transient) os << " to " << opt.transient_cap() << " (until settled)";
  os << " transient + " << opt.record << " recorded steps, "
     << (opt.mode == analysis::OrbitStartMode::continue_from_previous ? "continuation" : "fixed start") << " from "
     << start.source << "\n";
  if (resumed_slopes > 0) os << "resumed: " << resumed_slopes << " slopes were taken from the checkpoint\n";
  constexpr std::size_t kMaxRanges = 40;
  for (std::size_t i = 0; i < ranges.size() && i < kMaxRanges; ++i) {
    const auto& x = ranges[i];
    std::ostringstream span;
    span << std::setprecision(6) << x.slope_from;
    if (x.count > 1) span << " .. " << x.slope_to;
    os << "  " << std::left << std::setw(32) << regime_label(x) << std::setw(24) << span.str() << "(" << x.count
       << (x.count == 1 ? " slope)" : " slopes)") << "\n";
  }
  if (ranges.size() > kMaxRanges) os << "  ... " << ranges.size() - kMaxRanges << " more ranges (see the summary CSV)\n";
  os << "totals:";
  for (const auto& [k, n] : counts) os << " " << k << " " << n << ";";
  os << "\n";
  // What the labels that are not plain periods claim, so that none is read as more than it is.
  if (counts.count("unsettled"))
    os << "unsettled: no stable cycle within " << opt.cluster_tol << " after " << opt.transient_cap()
       << " steps, and the Lyapunov exponent is not positive beyond " << analysis::kLyapunovSigmas
       << " standard errors and " << analysis::kLyapunovMinEFolds << " e-folds over its estimate\n";
  if (counts.count("fell"))
    os << "fell (no stable period-1 gait): Newton, continued from " << gait_source.source
       << ", finds none or only an unstable one at these slopes\n";
  if (counts.count("missed_gait"))
    os << "fell (period-1 gait missed): a stable period-1 gait exists at these slopes, but the walk from this start "
          "is outside its basin\n";
  os << "wrote " << options.out << (options.summary.empty() ? std::string() : " and " + options.summary) << "\n";
}

}  // namespace saunter::app
