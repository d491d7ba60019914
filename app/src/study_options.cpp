#include <cmath>
#include <filesystem>
#include <utility>

#include "detail/study_stages.hpp"
#include "saunter/app/study_job.hpp"
#include "saunter/app/training_task.hpp"
#include "saunter/io/model_file.hpp"
#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/output_path.hpp"

// The study's presets (the default and --quick), the checks of its options and their description.
namespace saunter::app {
namespace fs = std::filesystem;
using detail::learning_template;

StudyOptions StudyOptions::quick() {
  StudyOptions o;
  o.max_period = 4;
  o.orbit_slopes = 40;
  o.orbit_record = 32;
  o.orbit_transient_max = 1000;
  o.walk_steps = 40;
  o.basin_cells = 16;
  o.basin_steps = 40;
  o.compare_slopes = 3;
  o.compare_basin_cells = 8;
  o.compare_walk_steps = 40;
  o.compare_effort_starts = 2;
  o.sweep_slopes = 3;  // 0.04, 0.12, 0.2
  o.sweep_cells = 8;
  o.sweep_steps = 40;
  o.learning.seeds = 1;
  o.learning.intervals = false;  // one seed has no interval; the claims say so
  o.learning.training.budget = "3000-updates";
  o.learning_rough.seeds = 1;
  o.learning_rough.intervals = false;
  o.learning_rough.training.budget = "3000-updates";
  o.terrain_walks = 100;
  o.terrain_chain_cells = 0;  // Monte Carlo only
  return o;
}

StudyOptions StudyOptions::full() {
  StudyOptions o;
  o.learning_rough.seeds = 20;
  o.learning_rough.training.budget = "20000-updates";
  o.learning_rough.full_budget = true;  // every final policy after the whole budget, as data/studies/table2-rough
  return o;
}

LearningStudyOptions StudyOptions::default_learning_rough() {
  LearningStudyOptions l;
  l.threshold = set_training_task(l.training, "rough")->threshold;
  // 10 seeds keep the default study within its ten minutes; --full runs 20 (the power analysis).
  l.seeds = 10;
  l.training.budget = "10000-updates";
  l.training.trainer.eval_every = 1000;
  l.training.lockstep = true;
  return l;
}

LearningStudyOptions StudyOptions::default_learning() {
  LearningStudyOptions l;
  // 20 seeds per allocation (issue 27): with 3 no verdict can reach p < 0.05 (the permutation
  // test's smallest p is 0.1), and 20 still fit in the default study's ten minutes.
  l.seeds = 20;
  // The hard task of docs/learning.md (starts perturbed by up to 40%, threshold 0.85), where the
  // best fixed energy-shaping laws reach 80-86%: on the default 20% set every allocation reaches
  // 0.95 at its first evaluations and nothing is separated.
  l.threshold = set_training_task(l.training, "hard")->threshold;
  l.training.budget = "10000-updates";
  l.training.trainer.eval_every = 1000;
  l.training.lockstep = true;
  return l;
}

namespace {

// The output folder, the policy and the grids of stages 1-4 and 6.
void validate_output_and_grids(const StudyOptions& o) {
  require_option(!o.out.empty(), "out", o.out, "must name a folder");
  require_option(!fs::exists(o.out) || fs::is_directory(o.out), "out", o.out, "names a file; must be a folder");
  check_output_directory("out", o.out);
  require_option(std::isfinite(o.slope_min) && std::isfinite(o.slope_max) && o.slope_min < o.slope_max, "slope_min",
                 format_g(o.slope_min), "must be finite and below {slope_max}");
  require_option(o.max_period >= 1 && o.max_period <= 64, "max_period", std::to_string(o.max_period), "must be in [1, 64]");
  require_option(o.orbit_slopes >= 2, "orbit_slopes", std::to_string(o.orbit_slopes), "must be at least 2");
  require_option(o.orbit_record >= 2, "orbit_record", std::to_string(o.orbit_record), "must be at least 2");
  require_option(o.orbit_transient_max >= 0, "orbit_transient_max", std::to_string(o.orbit_transient_max), "must be >= 0");
  require_option(o.walk_steps >= 1, "walk_steps", std::to_string(o.walk_steps), "must be at least 1");
  require_option(o.basin_cells >= 2, "basin_cells", std::to_string(o.basin_cells), "must be at least 2");
  require_option(o.basin_steps >= 1, "basin_steps", std::to_string(o.basin_steps), "must be at least 1");
  require_option(o.compare_slopes >= 1, "compare_slopes", std::to_string(o.compare_slopes), "must be at least 1");
  require_option(o.compare_slope_min <= o.compare_slope_max, "compare_slope_min", format_g(o.compare_slope_min),
                 "must be at most {compare_slope_max}");
  require_option(o.compare_basin_cells >= 0, "compare_basin_cells", std::to_string(o.compare_basin_cells), "must be >= 0");
  require_option(!o.policy.empty() ? fs::is_regular_file(o.policy) : true, "policy", o.policy, "no such file");
  require_option(std::isfinite(o.sweep_slope_min) && std::isfinite(o.sweep_slope_max) && o.sweep_slope_min <= o.sweep_slope_max,
                 "sweep_slope_min", format_g(o.sweep_slope_min), "must be finite and at most {sweep_slope_max}");
  require_option(o.sweep_slopes >= 1, "sweep_slopes", std::to_string(o.sweep_slopes), "must be at least 1");
  require_option(o.sweep_cells >= 2, "sweep_cells", std::to_string(o.sweep_cells), "must be at least 2");
  require_option(o.sweep_steps >= 1, "sweep_steps", std::to_string(o.sweep_steps), "must be at least 1");
  require_option(!o.terrain_sd.empty(), "terrain_sd", "", "give at least one roughness value");
  for (double sd : o.terrain_sd)
    require_option(std::isfinite(sd) && sd >= 0.0, "terrain_sd", format_g(sd), "must be finite and >= 0");
  require_option(o.terrain_walks >= 1, "terrain_walks", std::to_string(o.terrain_walks), "must be at least 1");
  require_option(o.terrain_chain_cells >= 0 && o.terrain_chain_cells <= 64, "terrain_chain_cells",
                 std::to_string(o.terrain_chain_cells), "must be in [0, 64]");
  require_option(o.terrain_max_steps >= 1, "terrain_max_steps", std::to_string(o.terrain_max_steps), "must be at least 1");
}

// Stage 8's ranges: the foot radius, the compass gait's mass ratio, the chart.
void validate_design(const StudyOptions& o) {
  require_option(std::isfinite(o.design_r_min) && std::isfinite(o.design_r_max) && 0.0 < o.design_r_min &&
                     o.design_r_min < o.design_r_max && o.design_r_max < 1.0,
                 "design_r_min", format_g(o.design_r_min), "must be in (0, design_r_max) with design_r_max below 1");
  require_option(!o.design_r_starts.empty(), "design_r_starts", "", "give at least one start radius");
  for (double r : o.design_r_starts)
    require_option(r >= o.design_r_min && r <= o.design_r_max, "design_r_starts", format_g(r),
                   "must be in [design_r_min, design_r_max]");
  // The compass gait's map starts at its own m2, which the range must hold.
  const double m2 = make_model("compass-gait")->parameters_json().at("m2").get<double>();
  require_option(std::isfinite(o.design_m2_min) && std::isfinite(o.design_m2_max) && 0.0 < o.design_m2_min &&
                     o.design_m2_min <= m2 && m2 <= o.design_m2_max && o.design_m2_min < o.design_m2_max,
                 "design_m2_min", format_g(o.design_m2_min),
                 "must be positive, and [design_m2_min, design_m2_max] must hold the compass gait's own m2 = " +
                     format_g(m2) + " (where its curves start)");
  require_option(o.design_chart_points >= 2, "design_chart_points", std::to_string(o.design_chart_points), "must be at least 2");
}

// The study's ground: its options, and a profile that does not wrap must hold the longest walk of
// the stages it is under (the learning study's own walks are checked with its options).
void validate_terrain(const StudyOptions& o) {
  terrain_options_spec().check(o.terrain);
  {  // a profile that does not wrap must hold the longest walk of the stages it is under
    const Terrain t = o.terrain.walk_terrain().terrain;
    for (const auto& [what, steps] : {std::pair<const char*, long>{"the Table 3 walks", o.walk_steps},
                                      {"the basin cells", o.basin_steps},
                                      {"the comparison's walks", o.compare_walk_steps}}) {
      try {
        t.check_length(steps);
      } catch (const OptionError& e) {
        throw OptionError("terrain", o.terrain.terrain, std::string(what) + " walk " + std::to_string(steps) + " steps: " + e.reason());
      }
    }
  }
}

// A learning stage's own checks (`name`: learning or learning_rough, as the fields are named), here
// so that bad input stops the study before any stage runs. `ground`: the terrain it trains on.
void validate_learning(const LearningStudyOptions& l, const std::string& name, const TerrainSettings& ground,
                       bool may_skip) {
  const auto field = [&](const char* f) { return name + "." + f; };
  if (may_skip && l.seeds == 0) return;  // the stage is left out
  require_option(l.seeds >= 1 && l.seeds <= 100, field("seeds"), std::to_string(l.seeds),
                 may_skip ? "must be in [1, 100], or 0 to leave the stage out" : "must be in [1, 100]");
  require_option(!l.intervals || l.seeds >= 2, field("seeds"), std::to_string(l.seeds),
                 "must be at least 2 for confidence intervals (or set " + field("intervals") + " false)");
  require_option(l.threshold > 0.0 && l.threshold <= 1.0, field("threshold"), format_g(l.threshold), "must be in (0, 1]");
  require_option(l.bootstrap >= 1000, field("bootstrap"), std::to_string(l.bootstrap), "must be at least 1000");
  require_option(l.statistic == "iqm" || l.statistic == "median", field("statistic"), l.statistic,
                 "must be one of iqm, median");
  require_option(!l.presets.empty(), field("presets"), "", "give at least one noise allocation");
  for (const auto& p : l.presets) check_preset(p, field("presets"));
  // Reproducible on one commit: a budget of updates, not of wall time, and lock-step training.
  const std::string& b = l.training.budget;
  require_option(b.size() > 7 && b.substr(b.size() - 7) == "updates", field("training.budget"), b,
                 "must be a number of updates (e.g. 10000-updates), so that the study does not depend on wall time");
  require_option(l.training.lockstep, field("training.lockstep"), "false",
                 "must be set, so that every run is bit-identical for its seed");
  TrainingSpec on_ground = learning_template(l.training);
  on_ground.terrain = ground;
  (void)on_ground.resolved();  // the hyper-parameters' own checks, and the terrain's length
}

}  // namespace

void StudyOptions::validate() const {
  validate_output_and_grids(*this);
  validate_design(*this);
  validate_terrain(*this);
  validate_learning(learning, "learning", terrain, false);  // on the study's ground
  validate_learning(learning_rough, "learning_rough", learning_rough.training.terrain, true);  // its own
}

const OptionSpec<StudyOptions>& study_options_spec() {
  static const OptionSpec<StudyOptions> spec = [] {
    OptionSpec<StudyOptions> s;
    // Each replaces the whole options; both are applied before the other flags (which then change
    // single values), and they exclude each other. Read back as "is this that study" from a field
    // where it differs from the default one.
    const auto is_quick = [](const StudyOptions& o) { return o.orbit_slopes == StudyOptions::quick().orbit_slopes; };
    const auto is_full = [](const StudyOptions& o) {
      return o.learning_rough.seeds == StudyOptions::full().learning_rough.seeds;
    };
    const auto preset = [](const char* name, StudyOptions (*make)(), bool (*other)(const StudyOptions&),
                           const char* other_name) {
      return [=](StudyOptions& o, bool v) {
        if (!v) return;
        require_option(!other(o), name, "", std::string("cannot be given with {") + other_name + "}");
        o = make();
      };
    };
    s.add_access<bool>("quick", is_quick, preset("quick", &StudyOptions::quick, is_full, "full"),
                       "small grids and few slopes (at most about 2 minutes on 2 cores)")
        .applied_first();
    s.add_access<bool>("full", is_full, preset("full", &StudyOptions::full, is_quick, "quick"),
                       "the default study with the rough task's learning study at 20 seeds and 20,000 updates (about "
                       "20 minutes on 2 cores; the committed report)")
        .applied_first();
    s.add("out", &StudyOptions::out, "output folder (report.md, report.html, one folder per stage)")
        .as(OptionRole::output);
    s.include(terrain_options_spec(), [](StudyOptions& o) -> TerrainSettings& { return o.terrain; });
    return s;
  }();
  return spec;
}

}  // namespace saunter::app
