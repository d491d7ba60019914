#include "saunter/analysis/controller_comparison.hpp"
#include "saunter/analysis/perturbed_starts.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/model/slope_trig.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "saunter/analysis/basin_map.hpp"
#include "saunter/analysis/closed_loop.hpp"
#include "saunter/analysis/fixed_point_search.hpp"
#include "saunter/analysis/walk_summary.hpp"
#include "saunter/control/passive_controller.hpp"
#include "saunter/io/initial_states.hpp"
#include "saunter/io/run_metadata.hpp"
#include "saunter/util/section_bytes.hpp"
#include "detail/item_codec.hpp"

namespace saunter::analysis {

void ComparisonOptions::validate() const {
  require_option(!controllers.empty(), "controllers", "", "give at least one controller");
  require_valid_slope("slope_min", slope_min);
  require_valid_slope("slope_max", slope_max);
  require_option(slope_min <= slope_max, "slope_min", format_g(slope_min), "must be <= {slope_max} = " + format_g(slope_max));
  require_option(slopes >= 1, "slopes", std::to_string(slopes), "must be >= 1");
  require_option(basin_cells >= 0 && basin_cells <= 1000, "basin_cells", std::to_string(basin_cells), "must be in [0, 1000]");
  require_option(basin_steps >= 1, "basin_steps", std::to_string(basin_steps), "must be >= 1");
  require_option(walk_steps >= 1, "walk_steps", std::to_string(walk_steps), "must be >= 1");
  require_option(effort_starts >= 0 && effort_starts <= 10000, "effort_starts", std::to_string(effort_starts),
                 "must be in [0, 10000]");
  require_option(perturbation >= 0.0 && perturbation < 1.0, "perturbation", format_g(perturbation), "must be in [0, 1)");
  // As summarize_walk, which judges each walk with it.
  require_option(std::isfinite(convergence_tol) && convergence_tol > 0 && convergence_tol < 1, "convergence_tol",
                 format_g(convergence_tol), "must be in (0, 1)");
  require_option(threads >= 0 && threads <= 4096, "threads", std::to_string(threads), "must be in [0, 4096]");
}

namespace {

// The effort of walks, summed over their walked steps.
struct Effort {
  double effort = 0, duration = 0, abs_work = 0, distance = 0;
  long steps = 0;
  void add(const WalkResult& r) {
    for (const WalkStep& s : r.steps) {
      if (!s.result.walked()) continue;
      effort += s.result.effort;
      duration += s.result.duration;
      abs_work += std::abs(s.result.work);
      distance += s.result.step_length;
      ++steps;
    }
  }
};

std::string walk_outcome(StepMap& map, const StateVector& s0, double slope, TerrainStream& slopes, Controller& ctl,
                         long steps, double tol, long& converged_at, Effort& effort) {
  converged_at = -1;
  if (map.model().invalid_start(s0, slope)) return "invalid";
  WalkOptions w;
  w.steps = steps;
  const WalkResult r = walk(map, s0, slopes, ctl, w);
  effort.add(r);
  WalkSummaryOptions so;
  so.convergence_tol = tol;
  const WalkSummary sum = summarize_walk(r, s0, so);
  if (sum.fell) return std::string(to_string(sum.fall_reason));
  if (sum.converged_at) {
    converged_at = *sum.converged_at;
    return "converged";
  }
  return "walking";
}

}  // namespace

double comparison_slope(const ComparisonOptions& opt, int k) {
  return opt.slopes == 1 ? opt.slope_min : opt.slope_min + (opt.slope_max - opt.slope_min) * k / (opt.slopes - 1);
}

SlopeComparison compare_at_slope(const ModelPtr& model, const IntegratorOptions& iopt, const ComparisonOptions& opt,
                                 int k, int basin_threads, const ComparisonProgress& on_row,
                                 const WalkTerrain& terrain) {
  opt.validate();
  if (k < 0 || k >= opt.slopes)
    throw std::invalid_argument("compare_at_slope: slope " + std::to_string(k) + " is not on the grid of " +
                                std::to_string(opt.slopes));
  SlopeComparison out;
  out.index = k;
  std::vector<ComparisonRow>& rows = out.rows;
  const int d = model->section_dim();
  double total_mass = 1.0;
  const auto params = model->parameters_json();
  if (params.contains("m1") && params.contains("m2")) total_mass = 2 * params["m1"].get<double>() + params["m2"].get<double>();
  const double g = params.contains("g") ? params["g"].get<double>() : 1.0;
  const double slope = comparison_slope(opt, k);
  out.slope = slope;
  const auto passive = passive_gait(model, slope, iopt, opt.seed);
  // The same perturbed starts for every controller at this slope.
  const std::vector<StateVector> starts =
      passive && opt.effort_starts > 0
          ? perturbed_starts(*model, passive->state, slope, opt.effort_starts, opt.perturbation, opt.seed,
                             static_cast<std::uint64_t>(k))
          : std::vector<StateVector>{};
  terrain.terrain.check_length(opt.walk_steps);
  const ResolvedTerrains ground(terrain.terrain, {slope});
  const auto walk_index = static_cast<std::uint64_t>(k) * static_cast<std::uint64_t>(2 + opt.effort_starts);
  // Walk w of this slope's walks, the same for every controller.
  auto slopes_of = [&](std::uint64_t w) { return TerrainStream(ground.at(slope), slope, terrain.seed, walk_index + w); };
  for (const std::string& spec : opt.controllers) {
    ComparisonRow row;
    row.controller = spec;
    row.slope = slope;
    std::unique_ptr<Controller> ctl;
    try {
      ctl = make_closed_loop(spec, model, iopt, slope);
    } catch (const std::invalid_argument& e) {
      // energy-best without a reference gait at this slope is a result of the comparison.
      if (spec.rfind("energy-best", 0) != 0) throw;
      row.status = e.what();
      row.assessment = "n/a";
      rows.push_back(row);
      if (on_row) on_row();
      continue;
    }
    row.resolved = ctl->name();
    row.status = "ok";
    StepMap map(model, iopt);
    SearchOptions so;
    so.seed = opt.seed;
    std::vector<FixedPoint> gaits = search_fixed_points(map, slope, *ctl, so);
    // Newton from the passive gait too: closed loops that keep it (energy shaping about it) can
    // have a slow direction that makes the search's residual flat.
    if (passive) {
      FixedPoint fp = find_fixed_point(map, passive->state, slope, *ctl);
      if (fp.converged()) gaits.push_back(std::move(fp));
    }
    std::sort(gaits.begin(), gaits.end(), [](const FixedPoint& x, const FixedPoint& y) {
      return x.floquet.spectral_radius < y.floquet.spectral_radius;
    });
    if (!gaits.empty()) {
      const FixedPoint& fp = gaits.front();
      row.gait = true;
      row.stable = fp.floquet.stable;
      row.spectral_radius = fp.floquet.spectral_radius;
      row.gait_state = fp.state;
      row.gait_period = fp.gait_period;
      const StepResult on = map.step(fp.state, slope, *ctl);
      row.step_length = on.step_length;
      row.gait_u_rms = std::sqrt(on.effort / on.duration);
      row.gait_cost_of_transport = std::abs(on.work) / (total_mass * g * on.step_length);
    }
    Effort effort;
    // The walks on the terrain; without preview the controller sees only its mean slope.
    const std::unique_ptr<Controller> blind =
        terrain.preview || terrain.flat() ? nullptr : terrain.view(ctl->clone(), slope);
    Controller& walker = blind ? *blind : *ctl;
    std::uint64_t w_ab = 0;
    for (const auto& [name, steps, outcome] : {std::tuple{"a", &row.steps_a, &row.outcome_a}, std::tuple{"b", &row.steps_b, &row.outcome_b}}) {
      TerrainStream slopes = slopes_of(w_ab++);
      StateVector s0 = d == 3 ? find_table3_state(name)->section : StateVector();
      if (d != 3) {
        *outcome = "n/a";
        continue;
      }
      *outcome = walk_outcome(map, s0, slope, slopes, walker, opt.walk_steps, opt.convergence_tol, *steps, effort);
    }
    for (std::size_t j = 0; j < starts.size(); ++j) {
      const auto c = terrain.view(ctl->clone(), slope);
      TerrainStream slopes = slopes_of(2 + j);
      WalkOptions w;
      w.steps = opt.walk_steps;
      const WalkResult r = walk(map, starts[j], slopes, *c, w);
      effort.add(r);
      if (!r.fell()) ++row.starts_walked;
    }
    row.walk_steps_walked = effort.steps;
    if (effort.steps > 0) {
      row.walk_u_rms = std::sqrt(effort.effort / effort.duration);
      row.walk_cost_of_transport = effort.abs_work / (total_mass * g * effort.distance);
    }
    if (opt.basin_cells > 0 && passive && row.gait && row.stable) {
      DirectBasinOptions bo;
      bo.slope = slope;
      bo.grid.base = passive->state;
      for (int c = 0; c < std::min(2, d); ++c) {
        BasinAxis ax;
        ax.coordinate = c;
        const double v = passive->state[c], half = 0.4 * std::max(std::abs(v), 1e-3);
        ax.lo = v - half, ax.hi = v + half, ax.cells = opt.basin_cells;
        bo.grid.axes.push_back(ax);
      }
      bo.follow.max_steps = opt.basin_steps;
      bo.follow.convergence_tol = opt.convergence_tol;
      bo.threads = basin_threads;
      const BasinMap bm = direct_basin_map(model, iopt, *ctl, bo);
      // The share of cells converging to the closed loop's own gait.
      long hits = 0;
      for (const CellOutcome& c : bm.cells) {
        if (c.label != CellLabel::converged) continue;
        const Attractor* a = bm.attractor(c.attractor);
        if (!a || a->period != 1) continue;
        if ((a->orbit.front() - row.gait_state).cwiseAbs().maxCoeff() < 1e-5) ++hits;
      }
      row.basin_fraction = static_cast<double>(hits) / static_cast<double>(bm.cells.size());
    }
    const bool falls_ab = row.outcome_a != "converged" && row.outcome_a != "walking" && row.outcome_a != "n/a" &&
                          row.outcome_b != "converged" && row.outcome_b != "walking" && row.outcome_b != "n/a";
    row.assessment = !row.gait               ? "no gait"
                     : !row.stable           ? "unstable"
                     : row.basin_fraction == 0 ? "stable, empty basin"
                     : falls_ab              ? "stable, falls from a and b"
                                             : "stable";
    rows.push_back(row);
    if (on_row) on_row();
  }
  return out;
}

std::vector<SlopeComparison> compare_controllers(const ModelPtr& model, const IntegratorOptions& iopt,
                                                 const ComparisonOptions& opt, std::vector<SlopeComparison> finished,
                                                 const ComparisonHooks& hooks, const WalkTerrain& terrain) {
  opt.validate();
  // Every controller before any work: a bad third one is not found seconds into the first slope.
  for (const std::string& spec : opt.controllers) check_closed_loop(spec, model, opt.slope_min);
  std::vector<std::optional<SlopeComparison>> done(static_cast<std::size_t>(opt.slopes));
  for (SlopeComparison& f : finished) {
    if (f.index < 0 || f.index >= opt.slopes || done[static_cast<std::size_t>(f.index)])
      throw std::invalid_argument("compare_controllers: finished slope " + std::to_string(f.index) +
                                  " is not a slope of the grid or is given twice");
    done[static_cast<std::size_t>(f.index)] = std::move(f);
  }
  std::vector<int> todo;
  for (int k = 0; k < opt.slopes; ++k)
    if (!done[static_cast<std::size_t>(k)]) todo.push_back(k);
  const long n = static_cast<long>(todo.size());
  const ParallelOptions popt{opt.threads, hooks.stop};
  // Maps do not depend on their thread count, so neither do the rows.
  const int basin_threads = inner_threads(popt, n);
  std::mutex mu;
  auto row_done = [&] {
    if (!hooks.on_row) return;
    const std::lock_guard<std::mutex> lock(mu);
    hooks.on_row();
  };
  auto commit = [&](SlopeComparison&& c) {
    const std::lock_guard<std::mutex> lock(mu);
    if (hooks.on_slope_done) hooks.on_slope_done(c);
    done[static_cast<std::size_t>(c.index)] = std::move(c);
  };
  auto at = [&](int k) { return compare_at_slope(model, iopt, opt, k, basin_threads, row_done, terrain); };
  // Only the gatherer knows which slopes a checkpoint holds, so a slope travels as its grid index.
  RemoteItems remote;
  remote.task = id_task("CTSK", [&](long i) { return todo[static_cast<std::size_t>(i)]; });
  remote.run = [&](const std::string& task, int) {
    const int k = static_cast<int>(read_id_task(task, "CTSK", opt.slopes, "slope"));
    SectionWriter res("CRES");
    detail::put(res, at(k));
    return section_bytes(res);
  };
  remote.accept = [&](long i, const std::string& result) {
    SectionReader res = read_section_bytes(result, "CRES");
    SlopeComparison c = detail::get_slope_comparison(res);
    res.finish();
    if (c.index != todo[static_cast<std::size_t>(i)]) res.corrupt("the result of another slope");
    const long rows = static_cast<long>(c.rows.size());
    for (long r = 0; r < rows; ++r) row_done();
    commit(std::move(c));
  };
  distributed_for(n, popt, hooks.distributor, [&](long i, int) { commit(at(todo[static_cast<std::size_t>(i)])); }, remote);
  std::vector<SlopeComparison> out;
  for (auto& c : done)
    if (c) out.push_back(std::move(*c));
  return out;
}

std::vector<ComparisonRow> compare_controllers(const ModelPtr& model, const IntegratorOptions& iopt,
                                               const ComparisonOptions& opt, const ComparisonProgress& on_row) {
  ComparisonHooks hooks;
  hooks.on_row = on_row;
  std::vector<ComparisonRow> rows;
  for (SlopeComparison& c : compare_controllers(model, iopt, opt, {}, hooks))
    for (ComparisonRow& r : c.rows) rows.push_back(std::move(r));
  return rows;
}

nlohmann::json comparison_parameters(const WalkerModel& model, const IntegratorOptions& iopt,
                                     const ComparisonOptions& opt, const WalkTerrain& terrain) {
  PassiveController passive;  // run_identity's one controller; the compared ones are "controllers"
  nlohmann::json j = run_identity(model, passive, iopt);
  j["controllers"] = opt.controllers;
  j["slope_min"] = opt.slope_min;
  j["slope_max"] = opt.slope_max;
  j["slopes"] = opt.slopes;
  j["basin_cells"] = opt.basin_cells;
  j["basin_steps"] = opt.basin_steps;
  j["walk_steps"] = opt.walk_steps;
  j["convergence_tol"] = opt.convergence_tol;
  j["effort_starts"] = opt.effort_starts;
  j["perturbation"] = opt.perturbation;
  j["seed"] = opt.seed;
  if (!terrain.flat()) j["terrain"] = terrain.json();  // flat: the checkpoints of before still resume
  return j;
}

}  // namespace saunter::analysis
