#include "saunter/app/continue_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>

#include "detail/vocabulary.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/app/start_state.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::app {

SlopeRange continue_default_range(const std::string& model) {
  constexpr double deg = std::numbers::pi / 180.0;
  if (model == "arc-foot") return {0.005, 0.2, 0.078};
  if (model == "compass-gait") return {0.5 * deg, 6.0 * deg, 3.0 * deg};
  if (model == "simplest") return {0.002, 0.0195, 0.005};
  return {0.02, 0.35, 0.1};
}

std::vector<std::pair<double, double>> stable_intervals(const analysis::Branch& b) {
  std::vector<std::pair<double, double>> out;
  bool in = false;
  for (const auto& p : b.points) {
    if (p.floquet.stable && !in) out.push_back({p.slope, p.slope}), in = true;
    if (p.floquet.stable)
      out.back().first = std::min(out.back().first, p.slope), out.back().second = std::max(out.back().second, p.slope);
    if (!p.floquet.stable) in = false;
  }
  return out;
}

const OptionSpec<ContinueOptions>& continue_options_spec() {
  static const OptionSpec<ContinueOptions> spec = [] {
    using O = ContinueOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    s.add("slope_min", &O::slope_min, "lower end of the slope interval (default per model)").in_unit("rad");
    s.add("slope_max", &O::slope_max, "upper end of the slope interval (default per model)").in_unit("rad");
    s.add("slope", &O::slope, "start slope (default per model, clamped into the interval)").in_unit("rad");
    s.add("guess", &O::guess, "start guess v1,v2,... (default: the most stable gait a seeded search finds)");
    s.add("period", &O::period, "period of the start gait");
    s.add("max_period", &O::max_period, "switch branches at period doublings up to this period");
    s.add("seed", &O::seed, "seed of the start search");
    // The step is the largest first step: an infinite one would silently become max_step.
    s.add("step", &O::step, "initial arclength step").above(0).also("initial_step");
    s.add("controller", &O::controller, controller_help()).as(OptionRole::controller);
    s.add("out", &O::out, "branches CSV").as(OptionRole::output);
    s.add("special", &O::special, "special points CSV");
    s.add("one_direction", &O::one_direction, "follow increasing slope only from the start");
    return s;
  }();
  return spec;
}

void ContinueOptions::validate() const { continue_options_spec().check(*this); }

ContinueResult run_continue(const ContinueOptions& o, const RunContext& ctx) {
  o.validate();
  ContinueResult r;
  r.options = o;
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  const auto ctl = analysis::make_closed_loop(o.controller, r.model, iopt, std::nullopt);
  r.controller = ctl->name();
  const SlopeRange def = continue_default_range(r.model->name());
  analysis::ContinuationOptions& c = r.continuation;
  c.slope_min = o.slope_min.value_or(def.lo);
  c.slope_max = o.slope_max.value_or(def.hi);
  c.max_period = o.max_period;
  c.newton.period = o.period;
  c.initial_step = std::min(o.step, c.max_step);
  c.both_directions = !o.one_direction;
  c.validate();
  r.start_slope = o.slope.value_or(std::clamp(def.start, c.slope_min, c.slope_max));
  require_valid_slope("slope", r.start_slope);
  require_option(r.start_slope >= c.slope_min && r.start_slope <= c.slope_max, "slope", format_g(r.start_slope),
                 "the start slope must lie in [{slope_min}, {slope_max}]");
  const std::vector<RunInput> inputs = run_inputs(continue_options_spec(), o);
  check_output("out", o.out, inputs);
  r.lock_output("out", o.out);
  check_output("special", o.special, inputs);
  check_distinct_outputs("out", o.out, "special", o.special);
  if (!o.special.empty()) r.lock_output("special", o.special);

  StepMap map(r.model, iopt);
  std::optional<StateVector> start;
  if (!o.guess.empty()) {
    const StateVector g = parse_section_state(o.guess, *r.model, "guess");
    if (auto why = r.model->invalid_start(g, r.start_slope)) throw OptionError("guess", "", *why);
    start = g;
    r.start_source = "--guess";
  } else {
    analysis::SearchOptions so;
    so.period = o.period;
    so.seed = o.seed;
    const auto found = analysis::search_fixed_points(map, r.start_slope, *ctl, so);
    if (!found.empty()) start = found.front().state, r.start_source = "search (most stable gait found)";
  }

  if (start) {
    r.result = analysis::continue_in_slope(map, *ctl, *start, r.start_slope, c);
  } else {
    analysis::SpecialPoint sp;
    sp.kind = analysis::SpecialKind::fall;
    sp.slope = r.start_slope;
    sp.period = o.period;
    sp.note = "no period-" + std::to_string(o.period) + " gait found at the start slope";
    r.result.special.push_back(sp);
  }

  r.meta = make_run_metadata(ctx.command_line, *r.model, *ctl, iopt,
                             o.guess.empty() ? std::optional<unsigned long long>(o.seed) : std::nullopt);
  r.meta["command"] = "continue";
  r.meta["slope_min"] = c.slope_min;
  r.meta["slope_max"] = c.slope_max;
  r.meta["start_slope"] = r.start_slope;
  r.meta["start_source"] = r.start_source;
  r.meta["period"] = o.period;
  r.meta["max_period"] = o.max_period;
  r.meta["locate_tolerance"] = c.locate_tolerance;
  r.meta["cascade"] = r.result.cascade;
  r.meta["feigenbaum_ratios"] = r.result.feigenbaum_ratios;
  return r;
}

ResultTable ContinueResult::branches_table() const {
  std::vector<long> branch, period, parent;
  std::vector<double> slope, gait_period, rho;
  std::vector<bool> stable;
  std::vector<StateVector> state;
  std::vector<std::vector<std::complex<double>>> mu;
  for (const auto& b : result.branches)
    for (const auto& p : b.points) {
      branch.push_back(b.id);
      period.push_back(b.period);
      parent.push_back(b.parent);
      slope.push_back(p.slope);
      state.push_back(p.state);
      gait_period.push_back(p.gait_period);
      rho.push_back(p.floquet.spectral_radius);
      stable.push_back(p.floquet.stable);
      mu.push_back(p.floquet.multipliers);
    }
  ResultTable t;
  t.add("branch", std::move(branch));
  t.add("period", std::move(period));
  t.add("parent", std::move(parent));
  t.add("slope", std::move(slope));
  t.add_states(model->section_names(), state);
  t.add("gait_period", std::move(gait_period));
  t.add("spectral_radius", std::move(rho));
  t.add("stable", std::move(stable));
  t.add_multipliers(mu, model->section_dim());
  return t;
}

ResultTable ContinueResult::special_table() const {
  const int d = model->section_dim();
  std::vector<std::string> kind, note;
  std::vector<long> branch, period;
  std::vector<double> slope, rho;
  std::vector<StateVector> state;
  std::vector<std::vector<std::complex<double>>> mu;
  for (const auto& sp : result.special) {
    kind.emplace_back(analysis::to_string(sp.kind));
    branch.push_back(sp.branch);
    period.push_back(sp.period);
    slope.push_back(sp.slope);
    state.push_back(sp.state.size() == d ? sp.state : StateVector());  // none: a boundary or a fall
    rho.push_back(sp.floquet.spectral_radius);
    mu.push_back(sp.floquet.multipliers);
    note.push_back(sp.note);
  }
  ResultTable t;
  t.add("type", std::move(kind));
  t.add("branch", std::move(branch));
  t.add("period", std::move(period));
  t.add("slope", std::move(slope));
  t.add_states(model->section_names(), state);
  t.add("spectral_radius", std::move(rho));
  t.add_multipliers(mu, d);
  t.add("note", std::move(note));
  return t;
}

void ContinueResult::write_files() const {
  const ResultTable branches = branches_table(), special = special_table();
  ResultTable::write_csvs({{&branches, options.out}, {&special, options.special}});
  write_metadata_beside(options.out, meta, "branches");
  write_metadata_beside(options.special, meta, "special_points");
}

nlohmann::json ContinueResult::json() const {
  const int d = model->section_dim();
  const auto names = model->section_names();
  nlohmann::json j;
  j["model"] = model->name();
  j["controller"] = controller;
  j["slope_min"] = continuation.slope_min;
  j["slope_max"] = continuation.slope_max;
  j["branches"] = nlohmann::json::array();
  for (const auto& b : result.branches) {
    nlohmann::json jb{{"branch", b.id}, {"period", b.period}, {"parent", b.parent}, {"points", b.points.size()}, {"end", b.end}};
    jb["slope_range"] = {b.points.front().slope, b.points.back().slope};
    jb["stable_intervals"] = nlohmann::json::array();
    for (const auto& [lo, hi] : stable_intervals(b)) jb["stable_intervals"].push_back({lo, hi});
    j["branches"].push_back(jb);
  }
  j["special_points"] = nlohmann::json::array();
  for (const auto& sp : result.special)
    j["special_points"].push_back(
        {{"type", analysis::to_string(sp.kind)},
         {"branch", sp.branch},
         {"period", sp.period},
         {"slope", sp.slope},
         {"state", sp.state.size() == d ? detail::section_json(sp.state, names) : nlohmann::json(nullptr)},
         {"multipliers", detail::multipliers_json(sp.floquet.multipliers)},
         {"note", sp.note}});
  j["cascade"] = result.cascade;
  j["feigenbaum_ratios"] = result.feigenbaum_ratios;
  return j;
}

void ContinueResult::report(std::ostream& os) const {
  os << std::setprecision(10) << "model " << model->name() << ", slopes [" << continuation.slope_min << ", "
     << continuation.slope_max << "] rad, start slope " << start_slope << " ("
     << (start_source.empty() ? "no gait" : start_source) << ")\n";
  for (const auto& b : result.branches) {
    os << "branch " << b.id << ": period " << b.period
       << (b.parent > 0 ? " (from branch " + std::to_string(b.parent) + ")" : "") << ", " << b.points.size()
       << " points, slope " << b.points.front().slope << " .. " << b.points.back().slope << " (ends: " << b.end << ")\n";
    for (const auto& [lo, hi] : stable_intervals(b)) os << "   stable for slope in [" << lo << ", " << hi << "]\n";
  }
  for (const auto& sp : result.special)
    os << analysis::to_string(sp.kind) << " on branch " << sp.branch << " (period " << sp.period << ") at slope "
       << std::setprecision(12) << sp.slope << std::setprecision(10) << (sp.note.empty() ? "" : ": " + sp.note) << "\n";
  if (!result.cascade.empty()) {
    os << "period-doubling cascade at slopes:";
    for (double c : result.cascade) os << " " << std::setprecision(12) << c;
    os << "\n";
  }
  if (!result.feigenbaum_ratios.empty()) {
    os << "Feigenbaum ratio estimates:";
    for (double f : result.feigenbaum_ratios) os << " " << std::setprecision(5) << f;
    os << " (theory: 4.6692)\n";
  }
  os << "wrote " << options.out << " and " << options.special << "\n";
}

}  // namespace saunter::app
