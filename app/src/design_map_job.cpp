#include "saunter/app/design_map_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <algorithm>
#include <iomanip>
#include <ostream>
#include <stdexcept>

#include "detail/vocabulary.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/app/continue_job.hpp"
#include "saunter/app/start_state.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/model/slope_trig.hpp"
#include "saunter/sim/step_map.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"

namespace saunter::app {

const OptionSpec<DesignMapOptions>& design_map_options_spec() {
  static const OptionSpec<DesignMapOptions> spec = [] {
    using O = DesignMapOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    s.add("parameter", &O::parameter,
          "second parameter: a name (r, m1, m2, c, l1, l2, J1, g) or a relation NAME,NAME:WEIGHT,... such as "
          "r,l2:-1,l1:-1 (foot radius at leg length held)");
    s.add("param_min", &O::param_min, "lower end of the parameter's range (default: half its value)");
    s.add("param_max", &O::param_max, "upper end of the parameter's range (default: 1.5 times its value)");
    s.add("slope_min", &O::slope_min, "lower end of the slope interval (default per model)").in_unit("rad");
    s.add("slope_max", &O::slope_max, "upper end of the slope interval (default per model)").in_unit("rad");
    s.add("slope", &O::slope, "start slope of the one-parameter run (default per model)").in_unit("rad");
    s.add("start_values", &O::start_values,
          "parameter values v1,v2,... where the one-parameter run looks for PD, fold and torus points to follow "
          "(default: the model's own value)");
    s.add("guess", &O::guess, "start guess v1,v2,... (default: the most stable gait a seeded search finds)");
    s.add("period", &O::period, "period of the start gait").in(1, 64);
    s.add("max_period", &O::max_period, "curves of the period-doubled gaits up to this period too").in(1, 64);
    s.add("seed", &O::seed, "seed of the start search");
    s.add("step", &O::step, "initial arclength step of the curves").above(0);
    s.add("max_step", &O::max_step, "largest arclength step of the curves").above(0);
    s.add("normal_form_step", &O::normal_form_step,
          "step along the critical eigenvector of the central differences that give the PD curves' normal-form "
          "coefficient (column pd_coefficient)")
        .in(1e-6, 0.1);
    s.add("out", &O::out, "curve points CSV").as(OptionRole::output);
    s.add("codim2", &O::codim2, "codimension-two points CSV");
    s.add("chart", &O::chart, "stability chart CSV: the period-1 gait's stable slope interval per parameter value");
    s.add("chart_points", &O::chart_points, "parameter values of the stability chart").in(2, 100000);
    return s;
  }();
  return spec;
}

void DesignMapOptions::validate() const {
  design_map_options_spec().check(*this);
  require_option(max_period >= period, "max_period", std::to_string(max_period), "must be >= {period}");
  require_option(step <= max_step, "step", format_g(step), "must be <= {max_step} = " + format_g(max_step));
}

namespace {

// The direction and its range, checked against the model before any work: an unknown name, a name
// given twice, an end of the range outside the model's valid parameters (the constraints are
// linear in the parameters, so the whole range is valid when both ends are).
analysis::CurveOptions resolve_curve(const DesignMapOptions& o, const WalkerModel& m) {
  analysis::CurveOptions c;
  try {
    c.direction = ParameterDirection::parse(o.parameter);
    c.direction.check_names(m.parameter_names(), m.name());
  } catch (const std::invalid_argument& e) {
    throw OptionError("parameter", o.parameter, e.what());
  }
  const double base = analysis::parameter_value(m, c.direction);
  c.param_min = o.param_min.value_or(0.5 * base);
  c.param_max = o.param_max.value_or(1.5 * base);
  require_option(c.param_min < c.param_max, "param_min", format_g(c.param_min),
                 "must be below {param_max} = " + format_g(c.param_max));
  require_option(!o.start_values.empty() || (base >= c.param_min && base <= c.param_max), "param_min", format_g(c.param_min),
                 "the range [{param_min}, {param_max}] must hold the model's own value " + c.direction.name() + " = " +
                     format_exact(base) + " (or give {start_values})");
  for (const auto& [field, v] : {std::pair<const char*, double>{"param_min", c.param_min}, {"param_max", c.param_max}}) {
    try {
      (void)m.moved_along(c.direction, v - base);
    } catch (const std::invalid_argument& e) {
      throw OptionError(field, format_g(v), std::string("leaves the model's valid parameters: ") + e.what());
    }
  }
  c.initial_step = o.step;
  c.max_step = o.max_step;
  c.normal_form_step = o.normal_form_step;
  c.min_step = std::min(1e-6, o.step);
  return c;
}

std::optional<StateVector> find_start(const DesignMapOptions& o, const ModelPtr& m, double slope,
                                      const IntegratorOptions& iopt, std::string& source) {
  if (!o.guess.empty()) {
    const StateVector g = parse_section_state(o.guess, *m, "guess");
    if (auto why = m->invalid_start(g, slope)) throw OptionError("guess", "", *why);
    source = "--guess";
    return g;
  }
  StepMap map(m, iopt);
  PassiveController ctl;
  analysis::SearchOptions so;
  so.period = o.period;
  so.seed = o.seed;
  const auto found = analysis::search_fixed_points(map, slope, ctl, so);
  if (found.empty()) return std::nullopt;
  source = "search (most stable gait found)";
  return found.front().state;
}

}  // namespace

DesignMapResult run_design_map(const DesignMapOptions& o, const RunContext& ctx) {
  o.validate();
  DesignMapResult r;
  r.options = o;
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  analysis::DesignMapOptions& a = r.analysis;
  a.curve = resolve_curve(o, *r.model);
  const SlopeRange def = continue_default_range(r.model->name());
  a.continuation.slope_min = a.curve.slope_min = o.slope_min.value_or(def.lo);
  a.continuation.slope_max = a.curve.slope_max = o.slope_max.value_or(def.hi);
  a.continuation.max_period = o.max_period;
  a.continuation.newton.period = o.period;
  a.continuation.locate_tolerance = 1e-10;
  a.threads = ctx.threads;
  a.start_values = o.start_values;
  for (double v : o.start_values)
    require_option(v >= a.curve.param_min && v <= a.curve.param_max, "start_values", format_g(v),
                   "each start value must lie in [{param_min}, {param_max}]");
  a.validate();
  r.start_slope = o.slope.value_or(std::clamp(def.start, a.continuation.slope_min, a.continuation.slope_max));
  require_valid_slope("slope", r.start_slope);
  require_option(r.start_slope >= a.continuation.slope_min && r.start_slope <= a.continuation.slope_max, "slope",
                 format_g(r.start_slope), "the start slope must lie in [{slope_min}, {slope_max}]");
  const std::vector<RunInput> inputs = run_inputs(design_map_options_spec(), o);
  check_output("out", o.out, inputs);
  check_output("codim2", o.codim2, inputs);
  check_output("chart", o.chart, inputs);
  check_distinct_outputs("out", o.out, "codim2", o.codim2);
  check_distinct_outputs("out", o.out, "chart", o.chart);
  check_distinct_outputs("codim2", o.codim2, "chart", o.chart);
  r.lock_output("out", o.out);
  r.lock_output("codim2", o.codim2);
  r.lock_output("chart", o.chart);

  if (auto start = find_start(o, r.model, r.start_slope, iopt, r.start_source)) {
    r.map = analysis::design_map(r.model, iopt, *start, r.start_slope, a);
    r.chart = analysis::stability_chart(r.map, r.model, iopt, *start, a, o.chart_points);
  } else
    r.map.base_param = analysis::parameter_value(*r.model, a.curve.direction);

  PassiveController passive;
  r.meta = make_run_metadata(ctx.command_line, *r.model, passive, iopt,
                             o.guess.empty() ? std::optional<unsigned long long>(o.seed) : std::nullopt);
  r.meta["command"] = "design-map";
  r.meta["parameter"] = a.curve.direction.name();
  r.meta["direction"] = a.curve.direction.str();
  r.meta["param_range"] = {a.curve.param_min, a.curve.param_max};
  r.meta["base_param"] = r.map.base_param;
  r.meta["slope_range"] = {a.curve.slope_min, a.curve.slope_max};
  r.meta["start_slope"] = r.start_slope;
  r.meta["start_source"] = r.start_source;
  r.meta["start_values"] = o.start_values;
  r.meta["period"] = o.period;
  r.meta["newton_tolerance"] = a.curve.tolerance;
  r.meta["curves"] = r.json()["curves"];
  return r;
}

ResultTable DesignMapResult::curves_table() const {
  std::vector<long> curve, period;
  std::vector<std::string> type;
  std::vector<double> slope, param, critical, rho, nf;
  std::vector<StateVector> state;
  std::vector<std::vector<std::complex<double>>> mu;
  for (const auto& c : map.curves)
    for (const auto& p : c.points) {
      curve.push_back(c.id);
      type.push_back(analysis::to_string(c.kind));
      period.push_back(c.period);
      slope.push_back(p.slope);
      param.push_back(p.param);
      state.push_back(p.state);
      critical.push_back(p.critical);
      rho.push_back(p.floquet.spectral_radius);
      nf.push_back(p.pd_coefficient);
      mu.push_back(p.floquet.multipliers);
    }
  ResultTable t;
  t.add("curve", std::move(curve));
  t.add("type", std::move(type));
  t.add("period", std::move(period));
  t.add("slope", std::move(slope));
  t.add("parameter", std::move(param));
  t.add_states(model->section_names(), state);
  t.add("critical", std::move(critical));
  t.add("spectral_radius", std::move(rho));
  t.add("pd_coefficient", std::move(nf));
  t.add_multipliers(mu, model->section_dim());
  return t;
}

ResultTable DesignMapResult::codim2_table() const {
  std::vector<std::string> type, note;
  std::vector<long> curve;
  std::vector<double> slope, param;
  std::vector<StateVector> state;
  for (const auto& c : map.codim2) {
    type.push_back(analysis::to_string(c.kind));
    curve.push_back(c.curve);
    slope.push_back(c.slope);
    param.push_back(c.param);
    state.push_back(c.state);
    note.push_back(c.note);
  }
  ResultTable t;
  t.add("type", std::move(type));
  t.add("curve", std::move(curve));
  t.add("slope", std::move(slope));
  t.add("parameter", std::move(param));
  t.add_states(model->section_names(), state);
  t.add("note", std::move(note));
  return t;
}

ResultTable DesignMapResult::chart_table() const {
  std::vector<double> param, lo, hi, width;
  std::vector<std::string> bound;
  std::vector<long> curve;
  for (const auto& row : chart) {
    param.push_back(row.param);
    lo.push_back(row.stable_min);
    hi.push_back(row.stable_max);
    width.push_back(row.stable_max - row.stable_min);
    bound.push_back(row.bound);
    curve.push_back(row.curve);
  }
  ResultTable t;
  t.add("parameter", std::move(param));
  t.add("stable_min", std::move(lo));
  t.add("stable_max", std::move(hi));
  t.add("width", std::move(width));
  t.add("bound", std::move(bound));
  t.add("curve", std::move(curve));
  return t;
}

void DesignMapResult::write_files() const {
  const ResultTable curves = curves_table(), codim2 = codim2_table(), stability = chart_table();
  ResultTable::write_csvs({{&curves, options.out}, {&codim2, options.codim2}, {&stability, options.chart}});
  write_metadata_beside(options.out, meta, "design_map_curves");
  write_metadata_beside(options.codim2, meta, "design_map_codim2");
  write_metadata_beside(options.chart, meta, "design_map_chart");
}

nlohmann::json DesignMapResult::json() const {
  nlohmann::json j;
  j["model"] = model->name();
  j["parameter"] = analysis.curve.direction.name();
  j["direction"] = analysis.curve.direction.str();
  j["base_param"] = map.base_param;
  j["curves"] = nlohmann::json::array();
  for (const auto& c : map.curves) {
    nlohmann::json jc{{"curve", c.id}, {"type", analysis::to_string(c.kind)}, {"period", c.period},
                      {"points", c.points.size()}, {"end_first", c.end_first}, {"end_last", c.end_last}};
    if (!c.points.empty()) {
      jc["first"] = {{"slope", c.points.front().slope}, {"parameter", c.points.front().param}};
      jc["last"] = {{"slope", c.points.back().slope}, {"parameter", c.points.back().param}};
    }
    j["curves"].push_back(jc);
  }
  j["codim2"] = nlohmann::json::array();
  for (const auto& c : map.codim2)
    j["codim2"].push_back({{"type", analysis::to_string(c.kind)}, {"curve", c.curve}, {"slope", c.slope},
                           {"parameter", c.param}, {"note", c.note}});
  j["skipped"] = map.skipped;
  return j;
}

void DesignMapResult::report(std::ostream& os) const {
  const std::string& name = analysis.curve.direction.name();
  os << std::setprecision(10) << "model " << model->name() << ", parameter " << analysis.curve.direction.str() << " in ["
     << analysis.curve.param_min << ", " << analysis.curve.param_max << "] (" << name << " = " << map.base_param
     << " at the start), slopes [" << analysis.curve.slope_min << ", " << analysis.curve.slope_max << "] rad\n";
  if (start_source.empty()) os << "no period-" << options.period << " gait found at the start slope " << start_slope << "\n";
  if (!start_source.empty() && map.curves.empty()) os << "the one-parameter run found no period doubling, fold or torus\n";
  for (const auto& c : map.curves) {
    os << "curve " << c.id << ": " << analysis::to_string(c.kind) << " of the period-" << c.period << " gait, "
       << c.points.size() << " points";
    if (!c.points.empty())
      os << ", from (slope " << c.points.front().slope << ", " << name << " " << c.points.front().param << ") to (slope "
         << c.points.back().slope << ", " << name << " " << c.points.back().param << ")";
    os << "\n   ends: " << c.end_first << " | " << c.end_last << "\n";
  }
  for (const auto& c : map.codim2)
    os << analysis::to_string(c.kind) << " on curve " << c.curve << " at slope " << c.slope << ", " << name << " "
       << c.param << "\n";
  for (const auto& s : map.skipped) os << "not followed: " << s << "\n";
  double best = 0.0, at = 0.0;
  for (const auto& row : chart)
    if (row.stable_max - row.stable_min > best) best = row.stable_max - row.stable_min, at = row.param;
  if (best > 0) os << "widest stable slope interval of the period-1 gait: " << best << " rad at " << name << " " << at << "\n";
  os << "wrote " << options.out << ", " << options.codim2 << " and " << options.chart << "\n";
}

}  // namespace saunter::app
