#include "saunter/app/evaluate_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "saunter/analysis/closed_loop.hpp"
#include "saunter/app/common_options.hpp"
#include "saunter/app/progress_sink.hpp"
#include "saunter/control/policy_controller.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/sim/ensemble_step_map.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {
namespace {

std::string percent(int n, int of) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << (of ? 100.0 * n / of : 0.0) << "%";
  return os.str();
}

std::string describe_outcome(const analysis::Table3Outcome& t) {
  if (t.outcome == "converged") return "converged (settled from step " + std::to_string(t.converged_at) + ")";
  if (t.outcome == "walking") return "walked all steps without settling on a period-1 gait";
  return "fell at step " + std::to_string(t.steps_walked + 1) + " (" + t.outcome + ")";
}

}  // namespace

const OptionSpec<EvaluateOptions>& evaluate_options_spec() {
  static const OptionSpec<EvaluateOptions> spec = [] {
    using O = EvaluateOptions;
    using E = analysis::EvaluationSetOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    s.at("model").help = "walker model (default: the policy's; arc-foot for a controller)";
    s.add("policy", &O::policy, "policy JSON file (docs/policy-format.md; Python: or a saunter.Policy); its model is used")
        .as(OptionRole::policy)
        .without_flag();
    s.add("controller", &O::controller, "evaluate this controller instead of a policy: " + controller_help())
        .as(OptionRole::controller);
    // The set's ranges are EvaluationSetOptions::validate's (the analysis layer checks its own options).
    const auto set = [](O& o) -> E& { return o.set; };
    s.add_ref("slope_min", [=](O& o) -> double& { return set(o).slope_min; }, "lowest slope of the grid").in_unit("rad");
    s.add_ref("slope_max", [=](O& o) -> double& { return set(o).slope_max; }, "highest slope of the grid").in_unit("rad");
    s.add_ref("slopes", [=](O& o) -> int& { return set(o).slopes; }, "slopes on the grid");
    s.add_ref("per_slope", [=](O& o) -> int& { return set(o).per_slope; }, "perturbed starts per slope");
    s.add_ref("perturbation", [=](O& o) -> double& { return set(o).perturbation; },
              "largest relative perturbation of each coordinate");
    s.add_ref("seed", [=](O& o) -> std::uint64_t& { return set(o).seed; }, "seed of the perturbed starts");
    s.add_ref("steps", [=](O& o) -> long& { return set(o).steps; }, "steps walked per case");
    s.add_ref("convergence_tol", [=](O& o) -> double& { return set(o).convergence_tol; },
              "converged: max over the last {window} steps of max_i |s_{k+1} - s_k|_i (section state) below this");
    s.add_ref("window", [=](O& o) -> int& { return set(o).window; },
              "last steps over which the change must stay below the tolerance");
    s.add_access<bool>(
        "no_table3", [](const O& o) { return !o.set.include_table3; }, [](O& o, bool v) { o.set.include_table3 = !v; },
        "leave out the Table 3 states a and b");
    s.add("lanes", &O::lanes,
          "cases walked together on SIMD lanes (0: auto, 8 on every SIMD target the processor runs; 1: one at a time, the "
          "scalar reference); for arc-foot walkers under per-step controllers and policies");
    s.add("out", &O::out, "CSV, one row per case (meta.json beside it)").as(OptionRole::output);
    s.include(terrain_options_spec(), [](O& o) -> TerrainSettings& { return o.terrain; });
    return s;
  }();
  return spec;
}

void EvaluateOptions::validate() const {
  evaluate_options_spec().check(*this);
  require_option(policy.empty() != controller.empty(), "policy", policy,
                 policy.empty() ? "give a policy file or {controller} SPEC (exactly one)"
                                : "and {controller} " + controller + " are both given: give exactly one");
  set.validate();
  validate_lanes(lanes);
  terrain.walk_terrain().terrain.check_length(set.steps);
}

EvaluateResult run_evaluate(const EvaluateOptions& o, const RunContext& ctx) {
  const std::vector<RunInput> inputs = run_inputs(evaluate_options_spec(), o);
  check_output("out", o.out, inputs);
  o.validate();
  require_option(ctx.threads >= 0, "threads", std::to_string(ctx.threads), "must be >= 0 (0: all cores)");
  // Named after the larger of the two factors of the case count.
  const bool by_slopes = o.set.slopes >= o.set.per_slope;
  const std::string size_field = by_slopes ? "slopes" : "per_slope";
  const std::string size_value = std::to_string(by_slopes ? o.set.slopes : o.set.per_slope);
  require_memory(size_field, size_value, 600.0 * (static_cast<double>(o.set.slopes) * o.set.per_slope + 2),
                 "the evaluation set");
  require_disk(size_field, size_value, o.out,
               250.0 * (static_cast<double>(o.set.slopes) * o.set.per_slope + 2), "the per-case CSV");

  EvaluateResult r;
  if (ctx.writes()) r.lock_output("out", o.out);
  r.options = o;
  r.threads = ctx.threads;
  std::unique_ptr<Controller> ctl;
  const IntegratorOptions iopt = o.model.integrator_options();
  if (!o.policy.empty()) {
    const std::string where = "policy file " + o.policy;
    auto net = std::make_shared<const PolicyNetwork>(PolicyNetwork::load(o.policy));
    if (!o.model.model.empty() && o.model.model != net->model)
      throw OptionError("model", o.model.model, where + " was made for model '" + net->model + "'");
    ModelSpec mo = o.model;
    mo.model = net->model;
    try {
      r.model = mo.make();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
    if (r.model->name() != net->model)
      throw std::invalid_argument(where + ": made for model '" + net->model + "', not '" + r.model->name() + "'");
    try {
      ctl = std::make_unique<PolicyController>(net, r.model->section_names(), "policy:" + o.policy);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
  } else {
    r.model = o.model.make();
    ctl = analysis::make_closed_loop(o.controller, r.model, iopt, std::nullopt);
  }
  r.controller = ctl->name();

  r.set = analysis::build_evaluation_set(r.model, iopt, o.set, o.terrain.walk_terrain());
  {
    ScopedProgress progress(ctx.progress, static_cast<long>(r.set.cases.size()), "cases");
    analysis::EvaluationHooks hooks;
    hooks.on_case_done = [&] { progress.advance(); };
    hooks.distributor = ctx.distributor;
    r.report_data = analysis::evaluate(r.set, *ctl, r.model, iopt, ctx.threads, hooks, o.lanes);
  }

  r.meta = make_run_metadata(ctx.command_line, *r.model, *ctl, iopt, o.set.seed);
  r.meta["command"] = "evaluate";
  if (!o.policy.empty()) r.meta["policy"] = o.policy;
  r.meta["evaluation_set"] = r.options_json();
  r.meta["evaluation_set"]["definition"] =
      "Table 3 states a and b at their slopes, then per grid slope per_slope starts: the passive period-1 gait "
      "of the slope (or of the nearest slope with one), each coordinate scaled by 1 + U(-p, p); success: walked "
      "all steps and max over the last `window` steps of max|s_{k+1} - s_k| < convergence_tol";
  if (!o.terrain.flat()) {  // flat: the meta.json of before
    r.meta["terrain"] = r.set.terrain.json();
    r.meta["evaluation_set"]["definition"] =
        "Table 3 states a and b at their slopes, then per grid slope per_slope starts: the passive period-1 gait "
        "of the slope (or of the nearest slope with one), each coordinate scaled by 1 + U(-p, p); case i walks on "
        "its own slopes (terrain with its mean at the case's slope unless given, seed terrain.seed, stream i); "
        "success: walked all steps (a section on rough ground does not settle; converged is still reported)";
  }
  r.meta["threads"] = ctx.threads;
  r.meta["lanes"] = r.report_data.lanes;
  if (ctx.distributor) r.meta["ranks"] = ctx.distributor->processes();
  r.meta["summary"] = r.summary_json();
  return r;
}

nlohmann::json EvaluateResult::options_json() const {
  const analysis::EvaluationSetOptions& s = options.set;
  return {{"slope_min", s.slope_min}, {"slope_max", s.slope_max},         {"slopes", s.slopes},
          {"per_slope", s.per_slope}, {"perturbation", s.perturbation},   {"steps", s.steps},
          {"convergence_tol", s.convergence_tol}, {"window", s.window}, {"include_table3", s.include_table3}};
}

nlohmann::json EvaluateResult::summary_json() const {
  const analysis::EvaluationSummary& s = report_data.summary;
  nlohmann::json per_slope = nlohmann::json::array();
  for (const auto& p : s.per_slope)
    per_slope.push_back({{"slope", p.slope},
                         {"cases", p.cases},
                         {"successes", p.successes},
                         {"walked", p.walked},
                         {"success_rate", p.rate()}});
  nlohmann::json table3 = nlohmann::json::array();
  for (const auto& t : s.table3)
    table3.push_back({{"label", t.label},
                      {"slope", t.slope},
                      {"outcome", t.outcome},
                      {"steps_walked", t.steps_walked},
                      {"converged_at", t.converged_at}});
  return {{"cases", s.cases},
          {"successes", s.successes},
          {"success_rate", s.success_rate},
          {"walked_rate", s.walked_rate},
          {"converged_rate", s.converged_rate},
          {"mean_converged_at",
           std::isfinite(s.mean_converged_at) ? nlohmann::json(s.mean_converged_at) : nlohmann::json()},
          {"per_slope", per_slope},
          {"table3", table3}};
}

ResultTable EvaluateResult::table() const {
  std::vector<long> idx, steps, conv_at;
  std::vector<std::string> label, outcome, reason;
  std::vector<bool> table3, converged, success;
  std::vector<double> slope, fc, wc, u, period;
  std::vector<StateVector> start;
  for (std::size_t i = 0; i < set.cases.size(); ++i) {
    const analysis::EvaluationCase& c = set.cases[i];
    const analysis::CaseResult& x = report_data.results[i];
    idx.push_back(static_cast<long>(i));
    label.push_back(c.label);
    table3.push_back(c.table3);
    slope.push_back(c.slope);
    start.push_back(c.start);
    steps.push_back(x.steps_walked);
    outcome.push_back(analysis::outcome(x));
    reason.emplace_back(to_string(x.fall_reason));
    converged.push_back(x.converged);
    conv_at.push_back(x.converged_at);
    fc.push_back(x.final_change);
    wc.push_back(x.window_change);
    u.push_back(x.mean_abs_u);
    period.push_back(x.mean_step_period);
    success.push_back(x.success());
  }
  ResultTable t;
  t.add("case", std::move(idx));
  t.add("label", std::move(label));
  t.add("table3", std::move(table3));
  t.add("slope", std::move(slope));
  t.add_states(model->section_names(), start);
  t.add("steps_walked", std::move(steps));
  t.add("outcome", std::move(outcome));
  t.add("fall_reason", std::move(reason));
  t.add("converged", std::move(converged));
  t.add("converged_at", std::move(conv_at));
  t.add("final_step_change", std::move(fc));
  t.add("window_step_change", std::move(wc));
  t.add("mean_abs_u", std::move(u));
  t.add("mean_step_period", std::move(period));
  t.add("success", std::move(success));
  return t;
}

void EvaluateResult::write_files() const {
  table().write_csv(options.out);
  write_metadata_beside(options.out, meta, "evaluation");
}

nlohmann::json EvaluateResult::json() const {
  nlohmann::json j;
  j["model"] = model->name();
  j["controller"] = controller;
  j["seed"] = options.set.seed;
  j["options"] = options_json();
  j["summary"] = summary_json();
  if (meta.contains("terrain")) j["terrain"] = meta["terrain"];
  j["seconds"] = report_data.seconds;
  j["out"] = options.out;
  return j;
}

void EvaluateResult::report(std::ostream& os) const {
  const analysis::EvaluationSummary& s = report_data.summary;
  const analysis::EvaluationSetOptions& o = options.set;
  os << "evaluation of " << controller << " on " << model->name() << ": " << s.cases << " cases (";
  if (!s.table3.empty()) os << "Table 3 a, b + ";
  os << o.slopes << " slopes x " << o.per_slope << " starts within " << 100 * o.perturbation
     << "% of the passive gait, seed " << o.seed << "), " << o.steps << " steps each\n";
  if (meta.contains("terrain"))
    os << "terrain " << meta["terrain"]["spec"].get<std::string>() << " (seed " << options.terrain.terrain_seed
       << ", preview " << options.terrain.preview << "; a mean left out is each case's slope): success is walking all "
       << "steps\n";
  os << "success " << percent(s.successes, s.cases) << " (" << s.successes << "/" << s.cases << "); walked all steps "
     << percent(s.walked, s.cases) << "; converged among those " << percent(s.converged, s.walked);
  if (std::isfinite(s.mean_converged_at)) os << "; settled after " << std::setprecision(3) << s.mean_converged_at << " steps on average";
  os << "\n";
  if (o.per_slope > 0) {
    os << std::left << std::setw(10) << "slope" << std::setw(10) << "success" << "walked\n";
    for (const auto& p : s.per_slope) {
      std::ostringstream sl;
      sl << std::fixed << std::setprecision(4) << p.slope;
      os << std::setw(10) << sl.str() << std::setw(10) << (std::to_string(p.successes) + "/" + std::to_string(p.cases))
         << p.walked << "/" << p.cases << "\n";
    }
  }
  for (const auto& t : s.table3) os << "Table 3 " << t.label << " (slope " << t.slope << "): " << describe_outcome(t) << "\n";
  std::ostringstream secs;
  secs << std::setprecision(3) << report_data.seconds;
  os << "wrote " << options.out << " (" << secs.str() << " s)\n";
}

}  // namespace saunter::app
