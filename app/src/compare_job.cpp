#include "saunter/app/compare_job.hpp"

#include "saunter/app/run_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <optional>
#include <ostream>
#include <sstream>

#include "saunter/app/common_options.hpp"
#include "saunter/analysis/comparison_checkpoint.hpp"
#include "saunter/app/progress_sink.hpp"
#include "saunter/app/resumable_run.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/output_path.hpp"
#include "saunter/util/resources.hpp"

namespace saunter::app {

const OptionSpec<CompareOptions>& compare_options_spec() {
  static const OptionSpec<CompareOptions> spec = [] {
    using O = CompareOptions;
    using C = analysis::ComparisonOptions;
    OptionSpec<O> s;
    s.include(model_options_spec(), [](O& o) -> ModelSpec& { return o.model; });
    // The ranges are ComparisonOptions::validate's (the analysis layer checks its own options).
    const auto c = [](O& o) -> C& { return o.comparison; };
    s.add_ref("controller", [=](O& o) -> std::vector<std::string>& { return c(o).controllers; },
              "a controller to compare (repeat the flag, or a list in Python): " + controller_help())
        .as(OptionRole::controller)
        .repeatable()
        .also("controllers");
    s.add_ref("slope_min", [=](O& o) -> double& { return c(o).slope_min; }, "lowest slope").in_unit("rad");
    s.add_ref("slope_max", [=](O& o) -> double& { return c(o).slope_max; }, "highest slope").in_unit("rad");
    s.add_ref("slopes", [=](O& o) -> int& { return c(o).slopes; }, "number of slopes on the grid");
    s.add_ref("basin_cells", [=](O& o) -> int& { return c(o).basin_cells; },
              "cells per axis of the standard basin slice (0: skip)");
    s.add_ref("basin_steps", [=](O& o) -> long& { return c(o).basin_steps; }, "steps per basin cell");
    s.add_ref("walk_steps", [=](O& o) -> long& { return c(o).walk_steps; },
              "steps from Table 3 states a and b and from the perturbed starts");
    s.add_ref("effort_starts", [=](O& o) -> int& { return c(o).effort_starts; },
              "perturbed starts per slope whose walks measure the effort (with Table 3 a and b)");
    s.add_ref("perturbation", [=](O& o) -> double& { return c(o).perturbation; },
              "relative perturbation of those starts per coordinate");
    s.add_ref("seed", [=](O& o) -> std::uint64_t& { return c(o).seed; }, "seed of the fixed-point searches");
    s.add("out", &O::out, "CSV, one row per controller and slope").as(OptionRole::output);
    s.include(terrain_options_spec(), [](O& o) -> TerrainSettings& { return o.terrain; });
    return s;
  }();
  return spec;
}

void CompareOptions::validate() const {
  compare_options_spec().check(*this);
  comparison.validate();
  terrain.walk_terrain().terrain.check_length(comparison.walk_steps);
}

CompareResult run_compare(const CompareOptions& o, const RunContext& ctx) {
  o.validate();
  CompareResult r;
  r.options = o;
  r.comparison = o.comparison;
  r.comparison.threads = ctx.threads;
  r.comparison.validate();  // with the run's threads
  const std::vector<RunInput> inputs = run_inputs(compare_options_spec(), o);
  check_output("out", o.out, inputs);
  if (ctx.writes()) r.lock_output("out", o.out);
  const double rows = static_cast<double>(r.comparison.slopes) * static_cast<double>(r.comparison.controllers.size());
  require_memory("slopes", std::to_string(r.comparison.slopes), rows * (sizeof(analysis::ComparisonRow) + 200.0),
                 "the comparison's rows");
  r.model = o.model.make();
  const IntegratorOptions iopt = o.model.integrator_options();
  const analysis::ComparisonOptions& c = r.comparison;
  const analysis::WalkTerrain terrain = o.terrain.walk_terrain();
  const nlohmann::json params = analysis::comparison_parameters(*r.model, iopt, c, terrain);
  // Only the process that writes keeps (and reads) the checkpoint; the others run what it sends.
  const ResumableRun run(ctx, "out", o.out, analysis::ComparisonCheckpoint::path(o.out),
                         ctx.writes() ? analysis::ComparisonCheckpoint::exists(o.out) : ctx.resume);
  std::vector<analysis::SlopeComparison> finished;
  if (run.resuming() && ctx.writes()) finished = analysis::ComparisonCheckpoint::load(o.out, c, params);
  r.resumed_slopes = static_cast<long>(finished.size());

  PassiveController passive;
  r.meta = make_run_metadata(ctx.command_line, *r.model, passive, iopt, c.seed);
  r.meta["command"] = "compare";
  r.meta["controller"] = c.controllers;
  r.meta["slope_min"] = c.slope_min;
  r.meta["slope_max"] = c.slope_max;
  r.meta["slopes"] = c.slopes;
  r.meta["basin"] = {{"cells_per_axis", c.basin_cells},
                     {"steps", c.basin_steps},
                     {"slice", "first two section coordinates, +-40% around the passive period-1 gait of each slope"}};
  r.meta["walk_steps"] = c.walk_steps;
  r.meta["effort"] = {{"starts_per_slope", c.effort_starts},
                      {"perturbation", c.perturbation},
                      {"walks", "Table 3 a and b, and the perturbed starts around the passive gait of the slope"},
                      {"walk_u_rms", "sqrt(sum of integral u^2 dt / sum of step periods) over every step walked [N m]"},
                      {"walk_cost_of_transport", "sum |actuator work per step| / (m_total g sum of step lengths)"}};
  r.meta["convergence_tol"] = c.convergence_tol;
  if (!terrain.flat()) {  // flat: the meta.json of before
    r.meta["terrain"] = terrain.json();
    r.meta["terrain"]["walks"] =
        "Table 3 a and b and the perturbed starts walk on the terrain (walk w of slope k on stream "
        "k (2 + effort_starts) + w, the same for every controller); the gait, spectral_radius and basin_fraction "
        "are of the flat slope";
  }
  if (ctx.distributor) r.meta["ranks"] = ctx.distributor->processes();
  r.meta["resumed_slopes"] = r.resumed_slopes;

  std::vector<analysis::SlopeComparison> slopes;
  {
    std::optional<analysis::ComparisonCheckpoint> checkpoint;
    if (ctx.writes()) checkpoint.emplace(o.out, run.description(params), finished);
    const long per_slope = static_cast<long>(c.controllers.size());
    ScopedProgress progress(ctx.progress, static_cast<long>(c.slopes) * per_slope, "rows", r.resumed_slopes * per_slope);
    analysis::ComparisonHooks hooks;
    hooks.stop = ctx.stop;
    hooks.distributor = ctx.distributor;
    hooks.on_row = [&] { progress.advance(); };
    hooks.on_slope_done = [&](const analysis::SlopeComparison& s) {
      if (checkpoint) checkpoint->append(s);
    };
    slopes = analysis::compare_controllers(r.model, iopt, c, std::move(finished), hooks, terrain);
    if (checkpoint && static_cast<int>(slopes.size()) < c.slopes) checkpoint->write();
  }
  r.slopes_done = static_cast<long>(slopes.size());
  for (analysis::SlopeComparison& s : slopes)
    for (analysis::ComparisonRow& x : s.rows) r.rows.push_back(std::move(x));
  if (!r.complete())
    r.interrupted_note = run.interruption(std::to_string(r.slopes_done) + " of " + std::to_string(c.slopes) +
                                          " slopes finished");
  return r;
}

std::map<std::string, std::pair<double, double>> CompareResult::stable_intervals() const {
  std::map<std::string, std::pair<double, double>> interval;
  for (const auto& x : rows)
    if (x.assessment == "stable") {
      auto it = interval.find(x.controller);
      if (it == interval.end()) interval[x.controller] = {x.slope, x.slope};
      else it->second.first = std::min(it->second.first, x.slope), it->second.second = std::max(it->second.second, x.slope);
    }
  return interval;
}

ResultTable CompareResult::table() const {
  std::vector<std::string> controller, resolved, status, assessment, oa, ob;
  std::vector<double> slope, rho, basin, gp, sl, gu, gc, wu, wc;
  std::vector<bool> gait, stable;
  std::vector<long> sa, sb, wsw, stw;
  std::vector<StateVector> st;
  for (const auto& x : rows) {
    controller.push_back(x.controller);
    resolved.push_back(x.resolved);
    slope.push_back(x.slope);
    status.push_back(x.status);
    assessment.push_back(x.assessment);
    gait.push_back(x.gait);
    stable.push_back(x.stable);
    rho.push_back(x.spectral_radius);
    basin.push_back(x.basin_fraction);
    sa.push_back(x.steps_a);
    oa.push_back(x.outcome_a);
    sb.push_back(x.steps_b);
    ob.push_back(x.outcome_b);
    st.push_back(x.gait ? x.gait_state : StateVector());
    gp.push_back(x.gait_period);
    sl.push_back(x.step_length);
    gu.push_back(x.gait_u_rms);
    gc.push_back(x.gait_cost_of_transport);
    wu.push_back(x.walk_u_rms);
    wc.push_back(x.walk_cost_of_transport);
    wsw.push_back(x.walk_steps_walked);
    stw.push_back(x.starts_walked);
  }
  ResultTable t;
  t.add("controller", std::move(controller));
  t.add("resolved", std::move(resolved));
  t.add("slope", std::move(slope));
  t.add("status", std::move(status));
  t.add("assessment", std::move(assessment));
  t.add("gait", std::move(gait));
  t.add("stable", std::move(stable));
  t.add("spectral_radius", std::move(rho));
  t.add("basin_fraction", std::move(basin));
  t.add("steps_a", std::move(sa));
  t.add("outcome_a", std::move(oa));
  t.add("steps_b", std::move(sb));
  t.add("outcome_b", std::move(ob));
  t.add_states(model->section_names(), st);
  t.add("gait_period", std::move(gp));
  t.add("step_length", std::move(sl));
  t.add("gait_u_rms", std::move(gu));
  t.add("gait_cost_of_transport", std::move(gc));
  t.add("walk_u_rms", std::move(wu));
  t.add("walk_cost_of_transport", std::move(wc));
  t.add("walk_steps_walked", std::move(wsw));
  t.add("starts_walked", std::move(stw));
  return t;
}

void CompareResult::write_files() const {
  if (!complete()) return;
  table().write_csv(options.out);
  write_metadata_beside(options.out, meta, "comparison");
  OutputSet::after_commit([this] { analysis::ComparisonCheckpoint::remove(options.out); });
}

nlohmann::json CompareResult::json() const {
  nlohmann::json j;
  j["model"] = model->name();
  j["rows"] = nlohmann::json::array();
  // The CSV's columns but the gait state, its period and step length.
  const ResultTable t = table();
  for (std::size_t i = 0; i < t.rows(); ++i)
    j["rows"].push_back(t.row_json(
        i, {"controller", "resolved", "slope", "status", "assessment", "gait", "stable", "spectral_radius",
            "basin_fraction", "steps_a", "outcome_a", "steps_b", "outcome_b", "gait_u_rms", "gait_cost_of_transport",
            "walk_u_rms", "walk_cost_of_transport", "walk_steps_walked", "starts_walked"}));
  j["stable_interval"] = nlohmann::json::object();
  for (const auto& [c, iv] : stable_intervals()) j["stable_interval"][c] = {iv.first, iv.second};
  if (meta.contains("terrain")) j["terrain"] = meta["terrain"];
  return j;
}

void CompareResult::report(std::ostream& os) const {
  os << std::left << std::setw(28) << "controller" << std::setw(9) << "slope" << std::setw(28) << "assessment"
     << std::setw(10) << "radius" << std::setw(10) << "basin" << std::setw(17) << "from a" << std::setw(17) << "from b"
     << std::setw(13) << "walks u_rms" << "walks CoT\n";
  auto from = [](long steps, const std::string& outcome) {
    return outcome == "converged" ? "conv. " + std::to_string(steps) : outcome;
  };
  for (const auto& x : rows) {
    std::ostringstream radius, basin, u, cot;
    auto num = [](std::ostringstream& os, double v, int digits) {
      if (std::isnan(v)) os << "-";
      else os << std::setprecision(digits) << v;
    };
    num(radius, x.spectral_radius, 4);
    num(basin, x.basin_fraction, 3);
    num(u, x.walk_u_rms, 3);
    num(cot, x.walk_cost_of_transport, 3);
    os << std::setw(28) << x.controller.substr(0, 27) << std::setw(9) << x.slope << std::setw(28) << x.assessment
       << std::setw(10) << radius.str() << std::setw(10) << basin.str() << std::setw(17) << from(x.steps_a, x.outcome_a)
       << std::setw(17) << from(x.steps_b, x.outcome_b) << std::setw(13) << u.str() << cot.str() << "\n";
  }
  if (meta.contains("terrain"))
    os << "terrain " << meta["terrain"]["spec"].get<std::string>() << " (seed " << options.terrain.terrain_seed
       << ", preview " << options.terrain.preview
       << ") under the walks from a, b and the perturbed starts; gait, radius and basin on the flat slope\n";
  os << "stable walking on the slope grid (a stable gait with a non-empty basin):\n";
  const auto interval = stable_intervals();
  for (const auto& c : comparison.controllers) {
    auto it = interval.find(c);
    os << "  " << c << ": ";
    if (it == interval.end()) os << "none\n";
    else os << "[" << format_g(it->second.first) << ", " << format_g(it->second.second) << "]\n";
  }
  os << "wrote " << options.out << "\n";
}

}  // namespace saunter::app
