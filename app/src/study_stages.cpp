#include "detail/study_stages.hpp"

#include <stdexcept>

#include "saunter/app/basin_job.hpp"
#include "saunter/app/basin_sweep_job.hpp"
#include "saunter/app/bifurcation_job.hpp"
#include "saunter/app/compare_job.hpp"
#include "saunter/app/continue_job.hpp"
#include "saunter/app/design_map_job.hpp"
#include "saunter/app/learning_study_job.hpp"
#include "saunter/app/metastability_job.hpp"
#include "saunter/app/simulate_job.hpp"
#include "saunter/util/io_error.hpp"

namespace saunter::app::detail {
namespace {

// The stage key of a stage that walks: its own, plus the terrain's record (kind, parameters, seed,
// preview; as meta.json and a training run's identity have it) when it is not flat, so that a flat
// study's stages keep the identity they had before the study took a terrain.
nlohmann::json walking_key(nlohmann::json key, const TerrainSettings& t) {
  if (!t.flat()) key["terrain"] = t.walk_terrain().json();
  return key;
}

// 1. continuation with period doublings, and the orbit diagram
bool stage_continuation(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  const RunContext& ctx = plan.ctx;
  return p.stage("continuation", {{"slope_min", options.slope_min}, {"slope_max", options.slope_max}, {"max_period", options.max_period}},
                    [&](StudyStageRun& s) {
                      ContinueOptions c;
                      c.slope_min = options.slope_min, c.slope_max = options.slope_max;
                      c.max_period = options.max_period;
                      c.out = p.output(s, "branches.csv");
                      c.special = p.output(s, "special_points.csv");
                      const auto res = run_continue(c, ctx);
                      if (!res.failure().empty()) throw IoError(c.out, "continuation failed: " + res.failure());
                      p.after_job(s, "continuation");
                      res.write();
                      p.figure(s, "branches.csv", "branches.png");
                      return true;
                    });
}

bool stage_orbit(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  return p.stage("orbit",
               {{"slope_min", options.slope_min}, {"slope_max", options.slope_max}, {"slopes", options.orbit_slopes},
                {"record", options.orbit_record}, {"transient_max", options.orbit_transient_max}},
               [&](StudyStageRun& s) {
                 BifurcationOptions b;
                 b.diagram.slope_min = options.slope_min, b.diagram.slope_max = options.slope_max;
                 b.diagram.slope_count = options.orbit_slopes;
                 b.diagram.record = options.orbit_record;
                 b.diagram.transient_max = options.orbit_transient_max;
                 b.out = p.output(s, "orbit.csv");
                 b.summary = p.output(s, "orbit_summary.csv");
                 const auto res = run_bifurcation(b, p.job_context(b.out));
                 if (!p.kept(res)) return false;
                 res.write();
                 p.figure(s, "orbit.csv", "orbit.png");
                 return true;
               });
}

// 2. Table 3 walks
bool stage_walks(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  const RunContext& ctx = plan.ctx;
  const auto& cs = plan.controllers;
  const std::string& policy_id = plan.policy_id;
  return p.stage("walks",
               walking_key({{"slope_a", options.slope_a}, {"slope_b", options.slope_b}, {"steps", options.walk_steps},
                            {"policy", policy_id}},
                           options.terrain),
               [&](StudyStageRun& s) {
                 for (const char* st : {"a", "b"})
                   for (const auto& c : cs) {
                     SimulateOptions w;
                     w.init = st;
                     w.slope = st[0] == 'a' ? options.slope_a : options.slope_b;
                     w.steps = options.walk_steps;
                     w.controller = c.spec;
                     w.terrain = options.terrain;
                     const std::string stem = std::string(st) + "_" + c.label;
                     w.out = p.output(s, "steps_" + stem + ".csv");
                     w.trajectory = p.output(s, "trajectory_" + stem + ".csv");
                     w.dt = 0.01;
                     run_simulate(w, ctx).write();
                     p.after_job(s, "walk " + stem);
                     p.figure(s, "trajectory_" + stem + ".csv", "trajectory_" + stem + ".png");
                     if (ctx.stop_requested()) return false;
                   }
                 return true;
               });
}

// 3. basins at both slopes per controller
bool stage_basins(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  const RunContext& ctx = plan.ctx;
  const auto& cs = plan.controllers;
  const std::string& policy_id = plan.policy_id;
  return p.stage("basins",
               walking_key({{"slope_a", options.slope_a}, {"slope_b", options.slope_b}, {"cells", options.basin_cells},
                            {"steps", options.basin_steps}, {"policy", policy_id}},
                           options.terrain),
               [&](StudyStageRun& s) {
                 for (const char* st : {"a", "b"})
                   for (const auto& c : cs) {
                     BasinOptions b;
                     b.init = st;
                     b.slope = st[0] == 'a' ? options.slope_a : options.slope_b;
                     b.grid.cells = {options.basin_cells};
                     b.method.follow.max_steps = options.basin_steps;
                     b.controller = c.spec;
                     b.terrain = options.terrain;  // not flat: the direct method labels cells by survival
                     const std::string stem = "basin_" + std::string(st) + "_" + c.label;
                     b.out = p.output(s, stem + ".csv");
                     b.attractors = p.output(s, stem + "_attractors.csv");
                     b.no_png = true;  // the plot job draws the figure with axes and legend
                     const auto res = run_basin(b, p.job_context(b.out));
                     if (!p.kept(res)) return false;
                     if (!res.failure().empty()) throw IoError(b.out, "basin failed: " + res.failure());
                     res.write();
                     p.figure(s, stem + ".csv", stem + ".png");
                     if (ctx.stop_requested()) return false;
                   }
                 return true;
               });
}

// 3. basin size over slope per controller
bool stage_basin_sweep(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  const RunContext& ctx = plan.ctx;
  const auto& cs = plan.controllers;
  const std::string& policy_id = plan.policy_id;
  return p.stage("basin_sweep",
               {{"slope_min", options.sweep_slope_min}, {"slope_max", options.sweep_slope_max},
                {"slopes", options.sweep_slopes}, {"cells", options.sweep_cells}, {"steps", options.sweep_steps},
                {"policy", policy_id}},
               [&](StudyStageRun& s) {
                 for (const auto& c : cs) {
                   BasinSweepJobOptions b;
                   b.slope_min = options.sweep_slope_min, b.slope_max = options.sweep_slope_max;
                   b.slope_count = options.sweep_slopes;
                   b.grid.cells = {options.sweep_cells};
                   b.method.follow.max_steps = options.sweep_steps;
                   b.controller = c.spec;
                   b.out = p.output(s, "sweep_" + c.label + ".csv");
                   const auto res = run_basin_sweep(b, p.job_context(b.out));
                   if (!p.kept(res)) return false;
                   res.write();
                   p.figure(s, "sweep_" + c.label + ".csv", "sweep_" + c.label + ".png");
                   if (ctx.stop_requested()) return false;
                 }
                 return true;
               });
}

// 4. closed-loop comparison over slope
bool stage_compare(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  const auto& cs = plan.controllers;
  const std::string& policy_id = plan.policy_id;
  return p.stage("compare",
               walking_key({{"slope_min", options.compare_slope_min}, {"slope_max", options.compare_slope_max},
                            {"slopes", options.compare_slopes}, {"basin_cells", options.compare_basin_cells},
                            {"walk_steps", options.compare_walk_steps}, {"effort_starts", options.compare_effort_starts},
                            {"policy", policy_id}},
                           options.terrain),
               [&](StudyStageRun& s) {
                 CompareOptions c;
                 c.comparison.controllers.clear();
                 for (const auto& k : cs) c.comparison.controllers.push_back(k.spec);
                 c.comparison.slope_min = options.compare_slope_min, c.comparison.slope_max = options.compare_slope_max;
                 c.comparison.slopes = options.compare_slopes;
                 c.comparison.basin_cells = options.compare_basin_cells;
                 c.comparison.walk_steps = options.compare_walk_steps;
                 c.comparison.effort_starts = options.compare_effort_starts;
                 c.terrain = options.terrain;  // under the walks; the gait and basin fraction stay the flat slope's
                 c.out = p.output(s, "compare.csv");
                 const auto res = run_compare(c, p.job_context(c.out));
                 if (!p.kept(res)) return false;
                 res.write();
                 p.figure(s, "compare.csv", "compare.png");
                 return true;
               });
}

  // 5. the Table 2 learning study, on the hard task (on the study's ground) and on the rough task
  // (on its own); each keeps its finished runs in <stage>/runs/, so a stopped stage goes on inside
  // the job from its finished runs, and an unfinished lock-step run resumes from its checkpoint to
  // the run that never stopped (an interruption adds nothing to a run).
bool learning_stage(StudyPipeline& p, const StudyPlan& plan, StudyResult& r, const std::string& name,
                    const LearningStudyOptions& l) {
  const RunContext& ctx = plan.ctx;
  nlohmann::json runs = {{"presets", l.presets},        {"seeds", l.seeds},
                         {"first_seed", l.first_seed},  {"threshold", l.threshold},
                         {"full_budget", l.full_budget}, {"budget", l.training.budget},
                         {"training", learning_template(l.training).resolved().describe()}};
  if (!l.training.terrain.flat()) runs["mfpt"] = {l.mfpt_walks, l.mfpt_steps, l.mfpt_slope_or_default()};
  return p.stage(name, {{"runs", runs}}, [&](StudyStageRun& s) {
    LearningStudyOptions run = l;
    run.out = s.dir.string();
    run.training.eval_threads = ctx.threads;  // results do not depend on it
    const auto res = run_learning_study(run, ctx);
    p.after_job(s, "learning study");
    if (!res.complete()) {
      r.interrupted_note = "study stopped in the learning study (" + std::to_string(res.runs.size()) + " of " +
                           std::to_string(l.presets.size() * static_cast<std::size_t>(l.seeds)) +
                           " runs finished, kept); " + p.resume_line();
      return false;
    }
    for (const char* f : {"summary.csv", "curves.csv", "statistics.csv", "profiles.csv", "curve_statistics.csv"})
      p.output(s, f);
    res.write();
    p.figure(s, "curve_statistics.csv", "curve_statistics.png");
    p.figure(s, "statistics.csv", "statistics.png");
    p.figure(s, "profiles.csv", "profiles.png");
    return true;
  });
}

bool stage_learning(StudyPipeline& p, const StudyPlan& plan, StudyResult& r) {
  LearningStudyOptions l = plan.options.learning;
  l.training.terrain = plan.options.terrain;  // training, validation and evaluation on the study's ground
  return learning_stage(p, plan, r, "learning", l);
}

bool stage_learning_rough(StudyPipeline& p, const StudyPlan& plan, StudyResult& r) {
  if (plan.options.learning_rough.seeds == 0) return true;  // left out
  return learning_stage(p, plan, r, "learning_rough", plan.options.learning_rough);
}

// 6. rough terrain: the MFPT from the passive gait at slopes a and b by Monte Carlo, and beside it
// (terrain_chain_cells > 0) the chain on the reachable mesh: on lattices of half that and that
// many cells per coordinate, extrapolated over the two (docs/metastability.md), where the
// lattice is even and at least 8, else on that one lattice. Each walk draws its slopes from its
// own stream and the chain is the same bits for any thread count, so the numbers do not depend on
// threads or lanes; a stopped run resumes from the job's checkpoint.
int terrain_chain_levels(const StudyOptions& o) {
  return o.terrain_chain_cells >= 8 && o.terrain_chain_cells % 2 == 0 ? 2 : 1;
}

bool stage_terrain(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  const RunContext& ctx = plan.ctx;
  const auto& cs = plan.controllers;
  return p.stage("terrain",
               {{"slope_a", options.slope_a}, {"slope_b", options.slope_b}, {"sd", options.terrain_sd},
                {"walks", options.terrain_walks}, {"max_steps", options.terrain_max_steps},
                {"chain_cells", options.terrain_chain_cells}, {"chain_levels", terrain_chain_levels(options)},
                {"policy", plan.policy_id}},
               [&](StudyStageRun& s) {
                 for (const char* st : {"a", "b"}) {
                   MetastabilityOptions m;
                   m.slope = st[0] == 'a' ? options.slope_a : options.slope_b;
                   m.init = "gait";
                   m.controllers.clear();
                   for (const auto& c : cs) m.controllers.push_back(c.spec);
                   m.sd = options.terrain_sd;
                   m.method = options.terrain_chain_cells > 0 ? "both" : "mc";
                   m.walks = options.terrain_walks;
                   m.max_steps = options.terrain_max_steps;
                   if (options.terrain_chain_cells > 0) {
                     m.mesh = "reach", m.levels = terrain_chain_levels(options);
                     m.cells = m.levels == 2 ? options.terrain_chain_cells / 2 : options.terrain_chain_cells;
                   }
                   const std::string stem = std::string("mfpt_") + st;
                   m.out = p.output(s, stem + ".csv");
                   p.output(s, stem + ".meta.json");
                   if (m.method == "both") m.qsd = p.output(s, stem + "_qsd.csv");
                   RunContext c = p.job_context(m.out);
                   c.resume = std::filesystem::exists(m.out + ".partial.json");  // the job's checkpoint
                   const auto res = run_metastability(m, c);
                   if (!p.kept(res)) return false;
                   res.write();
                   p.figure(s, stem + ".csv", stem + ".png");
                   if (ctx.stop_requested()) return false;
                 }
                 return true;
               });
}

// 8. design: the PD, fold and torus curves of the passive period-1 gait over the arc-foot's foot
// radius and the compass gait's mass ratio, with their codim-2 points and stability charts. Each
// map takes seconds and has no checkpoint of its own: a stop takes effect after it.
bool stage_design(StudyPipeline& p, const StudyPlan& plan, StudyResult&) {
  const StudyOptions& options = plan.options;
  const RunContext& ctx = plan.ctx;
  return p.stage("design",
                 {{"r_min", options.design_r_min}, {"r_max", options.design_r_max}, {"r_starts", options.design_r_starts},
                  {"m2_min", options.design_m2_min}, {"m2_max", options.design_m2_max},
                  {"chart_points", options.design_chart_points}},
                 [&](StudyStageRun& s) {
                   for (const char* stem : {"arc_foot", "compass_gait"}) {
                     const bool arc = stem[0] == 'a';
                     DesignMapOptions d;
                     d.model.model = arc ? "arc-foot" : "compass-gait";
                     if (arc) {
                       d.parameter = "r,l2:-1,l1:-1";
                       d.param_min = options.design_r_min, d.param_max = options.design_r_max;
                       d.start_values = options.design_r_starts;
                       d.slope_min = 0.05, d.slope_max = 0.3;  // docs/design.md's map
                     } else {
                       d.parameter = "m2";
                       d.param_min = options.design_m2_min, d.param_max = options.design_m2_max;
                       d.max_step = 0.1;  // a wide range in m2: longer steps (docs/design.md)
                     }
                     d.chart_points = options.design_chart_points;
                     d.out = p.output(s, std::string(stem) + "_curves.csv");
                     d.codim2 = p.output(s, std::string(stem) + "_codim2.csv");
                     d.chart = p.output(s, std::string(stem) + "_chart.csv");
                     for (const char* f : {"_curves", "_codim2", "_chart"}) p.output(s, std::string(stem) + f + ".meta.json");
                     const auto res = run_design_map(d, ctx);
                     if (res.start_source.empty() || res.map.curves.empty())
                       throw IoError(d.out, "the design map found no curve to follow");
                     res.write();
                     p.after_job(s, std::string("design map ") + stem);
                     for (const char* f : {"_curves", "_chart"})
                       p.figure(s, std::string(stem) + f + ".csv", std::string(stem) + f + ".png");
                     if (ctx.stop_requested()) return false;
                   }
                   return true;
                 });
}

}  // namespace

bool run_study_stages(StudyPipeline& p, const StudyPlan& plan, StudyResult& r) {
  // A stage that stops between two of its jobs returns false without a note of its own: the note
  // is this one, so that no stop is ever taken for a finished study (which would write an empty report).
  auto stopped = [&] {
    if (!plan.ctx.stop_requested()) return false;
    if (r.interrupted_note.empty())
      r.interrupted_note = "study stopped; finished stages are kept; " + p.resume_line();
    return true;
  };
  using Stage = bool (*)(StudyPipeline&, const StudyPlan&, StudyResult&);
  for (Stage stage : {stage_continuation, stage_orbit, stage_walks, stage_basins, stage_basin_sweep, stage_compare,
                      stage_learning, stage_learning_rough, stage_terrain, stage_design}) {
    const bool done = stage(p, plan, r);
    if (stopped()) return false;
    if (!done) throw std::logic_error("study: a stage stopped without a stop request");
  }
  plan.ctx.boundary("before the report");
  return !stopped();
}

// The runs' common settings as an Ape-X spec (lockstep is refused for DDPG, which always runs
// so), to check them and to name them in the stage's identity.
TrainingSpec learning_template(const TrainingSpec& t) {
  TrainingSpec a = t;
  a.algo = "apex";
  a.actors = "";
  return a;
}

}  // namespace saunter::app::detail
