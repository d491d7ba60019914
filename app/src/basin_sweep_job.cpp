#include "saunter/app/basin_sweep_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <algorithm>
#include <iomanip>
#include <optional>
#include <ostream>
#include <sstream>

#include "detail/vocabulary.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/app/progress_sink.hpp"
#include "saunter/app/resumable_run.hpp"
#include "saunter/io/partial_results.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::app {

const OptionSpec<BasinSweepJobOptions>& basin_sweep_options_spec() {
  static const OptionSpec<BasinSweepJobOptions> spec = [] {
    using O = BasinSweepJobOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    add_basin_map_options(s);
    // The slope grid's ranges are BasinSweepOptions::validate's (it needs the model).
    s.add("slope_min", &O::slope_min, "smallest slope").in_unit("rad").needed();
    s.add("slope_max", &O::slope_max, "largest slope").in_unit("rad").needed();
    s.add("slopes", &O::slope_count, "number of evenly spaced slopes, both ends included").also("slope_count").needed();
    s.add("branch_tol", &O::branch_tol, "attractors of neighbouring slopes closer than this are one branch");
    s.add("controller", &O::controller, controller_help()).as(OptionRole::controller);
    s.add("out", &O::out, "basin-size CSV").as(OptionRole::output);
    return s;
  }();
  return spec;
}

void BasinSweepJobOptions::validate() const {
  basin_sweep_options_spec().check(*this);
  method.follow.validate();
}

BasinSweepResult run_basin_sweep(const BasinSweepJobOptions& o, const RunContext& ctx) {
  o.validate();
  BasinSweepResult r;
  r.options = o;
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  const analysis::BasinMethod method = o.method.method_kind();
  r.base = resolve_start(o.init, std::nullopt, *r.model, false);
  const auto ctl = analysis::make_closed_loop(o.controller, r.model, iopt, std::nullopt);
  r.controller = ctl->name();
  analysis::BasinSweepOptions& opt = r.sweep;
  opt.grid = o.grid.resolve(*r.model, r.base.section);
  opt.slope_min = o.slope_min;
  opt.slope_max = o.slope_max;
  opt.slope_count = o.slope_count;
  opt.method = method;
  opt.follow = o.method.follow;
  o.method.set_cell_mapping(opt);
  opt.threads = ctx.threads;
  opt.branch_tol = o.branch_tol;
  opt.validate(*r.model);
  const std::vector<RunInput> inputs = run_inputs(basin_sweep_options_spec(), o);
  check_output("out", o.out, inputs);
  if (ctx.writes()) r.lock_output("out", o.out);

  const nlohmann::json params = analysis::basin_sweep_parameters(*r.model, *ctl, iopt, opt);
  // Only the process that writes keeps (and reads) the checkpoint; the others run what it sends.
  const ResumableRun run(ctx, "out", o.out, PartialResults::path(o.out),
                         ctx.writes() ? analysis::BasinSweepCheckpoint::exists(o.out, *r.model) : ctx.resume);
  std::vector<analysis::SlopeBasins> finished;
  if (run.resuming() && ctx.writes()) finished = analysis::BasinSweepCheckpoint::load(o.out, *r.model, opt, params);
  r.resumed_slopes = static_cast<long>(finished.size());

  nlohmann::json& meta = r.meta;
  meta = make_run_metadata(ctx.command_line, *r.model, *ctl, iopt, std::nullopt);
  meta["command"] = "basin-sweep";
  meta["method"] = to_string(method);
  meta["slope_min"] = opt.slope_min;
  meta["slope_max"] = opt.slope_max;
  meta["slope_count"] = opt.slope_count;
  meta["grid"] = opt.grid.to_json(*r.model);
  meta["follow"] = analysis::follow_options_json(opt.follow);
  meta["samples_per_axis"] = params["samples_per_axis"];
  meta["outside_steps"] = params["outside_steps"];
  if (params.contains("mapped_grid")) meta["mapped_grid"] = params["mapped_grid"];
  meta["branch_tol"] = opt.branch_tol;
  meta["threads"] = ctx.threads;
  if (ctx.distributor) meta["ranks"] = ctx.distributor->processes();
  meta["base_section"] = detail::to_vector(r.base.section);
  meta["base_section_names"] = r.model->section_names();
  meta["base_source"] = r.base.source;
  meta["resumed_slopes"] = r.resumed_slopes;
  meta["fraction_of"] = opt.grid.dim() == 3 ? "volume of the 3-D box"
                        : opt.grid.dim() == 2 ? "area of the 2-D slice"
                                              : "length of the 1-D grid";
  {
    std::optional<analysis::BasinSweepCheckpoint> checkpoint;
    if (ctx.writes()) checkpoint.emplace(o.out, *r.model, run.description(params), finished);
    const long cells = opt.cells_per_map(*r.model);
    ScopedProgress progress(ctx.progress, cells * opt.slope_count, "cells", cells * r.resumed_slopes);
    analysis::BasinSweepHooks hooks;
    hooks.stop = ctx.stop;
    hooks.on_slope_done = [&](const analysis::SlopeBasins& s) {
      if (checkpoint) checkpoint->append(s);
    };
    hooks.distributor = ctx.distributor;
    hooks.on_cells = [&](long n) { progress.advance(n); };
    r.slopes = analysis::basin_sweep(r.model, iopt, *ctl, opt, std::move(finished), hooks);
    if (checkpoint) checkpoint->close();
  }
  if (!r.complete())
    r.interrupted_note = run.interruption(std::to_string(r.slopes.size()) + " of " + std::to_string(opt.slope_count) +
                                          " slopes finished");
  return r;
}

ResultTable BasinSweepResult::table() const {
  std::vector<double> slope, attractor, branch, period, rho, fraction;
  std::vector<long> cells;
  std::vector<std::string> outcome;
  std::vector<StateVector> st;
  for (const auto& s : slopes) {
    const double total = static_cast<double>(std::max(1L, s.total));
    for (const auto& a : s.attractors) {
      slope.push_back(s.slope);
      outcome.emplace_back("converged");
      attractor.push_back(a.attractor.id);
      branch.push_back(a.branch);
      period.push_back(a.attractor.period);
      st.push_back(a.attractor.orbit.at(0));
      rho.push_back(a.attractor.spectral_radius);
      cells.push_back(a.cells);
      fraction.push_back(static_cast<double>(a.cells) / total);
    }
    const std::pair<const char*, long> others[] = {
        {"walking", s.walking}, {"fell", s.fell}, {"invalid", s.invalid}, {"outside", s.outside}};
    for (const auto& [name, n] : others) {
      slope.push_back(s.slope);
      outcome.emplace_back(name);
      attractor.push_back(NAN);
      branch.push_back(NAN);
      period.push_back(NAN);
      st.emplace_back();
      rho.push_back(NAN);
      cells.push_back(n);
      fraction.push_back(static_cast<double>(n) / total);
    }
  }
  // Whole numbers with a missing value (attractor, branch, period) are doubles: NaN is the blank.
  ResultTable t;
  t.add("slope", std::move(slope));
  t.add("outcome", std::move(outcome));
  t.add("attractor", std::move(attractor));
  t.add("branch", std::move(branch));
  t.add("period", std::move(period));
  t.add_states(model->section_names(), st);
  t.add("spectral_radius", std::move(rho));
  t.add("cells", std::move(cells));
  t.add("fraction", std::move(fraction));
  return t;
}

void BasinSweepResult::write_files() const {
  if (!complete()) return;
  table().write_csv(options.out);
  write_metadata_beside(options.out, meta, "basin_sweep");
  OutputSet::after_commit([this] { analysis::BasinSweepCheckpoint::remove(options.out, *model); });
}

nlohmann::json BasinSweepResult::json() const {
  const auto names = model->section_names();
  nlohmann::json j;
  j["model"] = model->name();
  j["controller"] = controller;
  j["method"] = to_string(sweep.method);
  j["slope_min"] = sweep.slope_min;
  j["slope_max"] = sweep.slope_max;
  j["slopes"] = sweep.slope_count;
  j["grid"] = sweep.grid.to_json(*model);
  j["resumed_slopes"] = resumed_slopes;
  nlohmann::json js = nlohmann::json::array();
  for (const analysis::SlopeBasins& s : slopes) {
    const double total = static_cast<double>(std::max(1L, s.total));
    nlohmann::json ja = nlohmann::json::array();
    for (const auto& x : s.attractors)
      ja.push_back({{"attractor", x.attractor.id},
                    {"branch", x.branch},
                    {"period", x.attractor.period},
                    {"point", detail::section_json(x.attractor.orbit[0], names)},
                    {"spectral_radius", x.attractor.spectral_radius},
                    {"cells", x.cells},
                    {"fraction", static_cast<double>(x.cells) / total}});
    js.push_back({{"slope", s.slope},
                  {"cells", s.total},
                  {"attractors", ja},
                  {"walking", static_cast<double>(s.walking) / total},
                  {"fell", static_cast<double>(s.fell) / total},
                  {"invalid", static_cast<double>(s.invalid) / total},
                  {"outside", static_cast<double>(s.outside) / total}});
  }
  j["per_slope"] = js;
  j["out"] = options.out;
  return j;
}

void BasinSweepResult::report(std::ostream& os) const {
  os << "model " << model->name() << ", controller " << controller << ", " << to_string(sweep.method) << " maps of "
     << sweep.grid.cell_count() << " cells at " << sweep.slope_count << " slopes in [" << sweep.slope_min << ", "
     << sweep.slope_max << "] rad\n";
  if (resumed_slopes > 0) os << "resumed: " << resumed_slopes << " slopes were taken from the checkpoint\n";
  os << "  slope        basin fractions (branch: fraction), then the other outcomes (all add up to 1)\n";
  for (const analysis::SlopeBasins& s : slopes) {
    const double total = static_cast<double>(std::max(1L, s.total));
    std::ostringstream line;
    line << "  " << std::left << std::setw(12) << std::setprecision(6) << s.slope << " ";
    for (const auto& x : s.attractors)
      line << "b" << x.branch << " (period " << x.attractor.period << "): " << std::setprecision(4)
           << static_cast<double>(x.cells) / total << "  ";
    line << "fell " << std::setprecision(4) << static_cast<double>(s.fell) / total;
    for (const auto& [name, n] : {std::pair<const char*, long>{"walking", s.walking}, {"outside", s.outside},
                                  {"invalid", s.invalid}})
      if (n > 0) line << "  " << name << " " << std::setprecision(4) << static_cast<double>(n) / total;
    os << line.str() << "\n";
  }
  os << "wrote " << options.out << "\n";
}

}  // namespace saunter::app
