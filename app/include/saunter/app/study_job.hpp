#pragma once
/// Job `study`: the seed paper's study in one run, as a pipeline of the other jobs (continue,
/// bifurcation, simulate, basin, basin-sweep, compare, learning-study, metastability, design-map, plot): each stage writes
/// its CSVs, meta.json and figures under <out>/<stage>/ and a stage.json recording the options it
/// ran with, so a stage whose stage.json matches is reused and an interrupted study resumes; then
/// <out>/report.md and a
/// self-contained <out>/report.html (GitHub-flavoured Markdown, figures as data URIs). Every number in the report is
/// read back from the CSVs, so a reused stage reports exactly what a fresh one does; wall times
/// are the only numbers that differ between two runs on one commit, and each is written as
/// "<number> s wall" (strip_wall_times removes them).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/app/job_result.hpp"
#include "saunter/app/learning_study_job.hpp"
#include "saunter/app/option_spec.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/terrain_settings.hpp"

namespace saunter::app {

struct StudyOptions {
  std::string out = "study";        ///< output folder (created; may exist)
  double slope_a = 0.078;           ///< [rad] slope of seed Table 3 state a
  double slope_b = 0.121;           ///< [rad] slope of seed Table 3 state b
  std::string policy;               ///< learned policy JSON; "": the shipped policies/arc-foot-ddpg-per.json (app/shipped_data.hpp)
  /// Rough ground (default flat) under the stages that walk: the Table 3 walks (2), the basins at
  /// a and b (3: cells labelled by survival), the comparison's walks (4) and the learning study's
  /// training and evaluation (5), each at its own slope unless the terrain gives a mean. The
  /// continuation, orbit diagram, basin sweep, MFPT stage (6: its own family and roughness values)
  /// and design maps are of flat ground by what they compute. Part of those stages' identity.
  TerrainSettings terrain;
  // 1. continuation and orbit diagram
  int max_period = 8;               ///< continuation follows period doublings up to this period
  double slope_min = 0.02, slope_max = 0.2;  ///< [rad] interval of the continuation and the orbit diagram
  long orbit_slopes = 120;          ///< slopes of the orbit diagram
  long orbit_record = 64;           ///< steps recorded per slope
  long orbit_transient_max = 4000;  ///< cap of the adaptive transient
  // 2. Table 3 walks
  long walk_steps = 60;
  // 3. basins
  int basin_cells = 40;             ///< per axis of the theta1 x dtheta1 slice
  long basin_steps = 60;            ///< steps per cell
  // 4. compare over slope
  double compare_slope_min = 0.04, compare_slope_max = 0.16;
  int compare_slopes = 7;
  int compare_basin_cells = 16;
  long compare_walk_steps = 60;
  int compare_effort_starts = 4;
  // 3. basin size over slope (one basin-sweep per controller, the default box slice through the
  // default state; up to 0.2, beyond the passive end of walking, so that slope ranges can differ)
  double sweep_slope_min = 0.04, sweep_slope_max = 0.2;  ///< [rad]
  int sweep_slopes = 9;
  int sweep_cells = 16;             ///< per axis
  long sweep_steps = 60;            ///< steps per cell
  // 5. the Table 2 learning study; `out` is set by the study (<out>/learning). The defaults of
  // StudyOptions make it reproducible: update budgets and lock-step training (required), so that
  // the numbers do not depend on wall time or thread timing.
  LearningStudyOptions learning = default_learning();
  /// 5. the same on the rough task (docs/learning.md, "Tasks"; <out>/learning_rough): its own
  /// ground, whatever the study's; seeds 0 leaves the stage out.
  LearningStudyOptions learning_rough = default_learning_rough();
  // 6. rough terrain: the mean first-passage time (metastability job, Monte Carlo) from the passive
  // gait at slopes a and b, per controller; roughness values where every controller falls well
  // within the step cap (a censored walk costs max_steps steps; docs/study.md)
  std::vector<double> terrain_sd{0.05, 0.06, 0.07};  ///< [rad] standard deviations of a step's slope
  long terrain_walks = 300;         ///< Monte Carlo walks per controller, slope and roughness
  long terrain_max_steps = 10000;   ///< step cap of a walk (then censored)
  /// The Markov chain beside the Monte Carlo walks: cells per section coordinate of the lattice
  /// of its one level of the reachable mesh; 0: Monte Carlo only. On the arc-foot's 3-D section a
  /// lattice this coarse is biased low by 5-25% (docs/metastability.md); the report says so and
  /// judges by the walks.
  long terrain_chain_cells = 64;
  // 8. design: the passive period-1 gait's stable slopes over a design parameter (design-map jobs):
  // the arc-foot walker's foot radius with the leg length held at 1 (l2 = 1 - r, l1 = l2 - c), the
  // other parameters as Table 1, its curves started at design_r_starts; the compass gait's mass
  // ratio m2 (hip over leg mass), started at its own m2.
  double design_r_min = 0.05, design_r_max = 0.6;
  std::vector<double> design_r_starts{0.3, 0.5};  ///< where the torus curve of large radii is found too
  double design_m2_min = 2.0, design_m2_max = 40.0;
  int design_chart_points = 51;     ///< parameter values of each stability chart
  bool figures = true;              ///< draw the figures (also skipped, with a note, if gnuplot is missing)
  bool html = true;                 ///< render report.html (GitHub-flavoured Markdown, figures embedded)

  /// The --quick study: small grids and few slopes, one learning seed (about a minute on 2 cores).
  static StudyOptions quick();
  /// The --full study: the default one with the rough task's learning study at 20 seeds and
  /// 20,000 updates (the committed docs/study/report.md).
  static StudyOptions full();
  /// The learning study of the default study (its budget, evaluation interval, threshold, seeds).
  static LearningStudyOptions default_learning();
  /// The default study's learning study on the rough task (10 seeds, 10,000 updates).
  static LearningStudyOptions default_learning_rough();
  void validate() const;
};

/// The options of `study` a front end takes: --quick (the small study; it keeps --out, in either
/// order) and --out; the rest are the defaults of the study the report describes.
const OptionSpec<StudyOptions>& study_options_spec();

struct StudyStage {
  std::string name;                 ///< folder under out
  bool reused = false;              ///< outputs taken from an earlier run with the same options
  double seconds = 0.0;             ///< time this run spent on it (0 when reused)
  std::vector<std::string> figures; ///< paths relative to out
  /// Why a stage whose options had not changed was computed again ("" otherwise): a file it wrote
  /// was changed or removed since (stage.json records each file's checksum).
  std::string rerun_reason;
};

class StudyResult final : public JobResult {
 public:
  StudyOptions options;
  std::vector<StudyStage> stages;
  std::string report_md;            ///< the text of report.md
  std::string figures_note;         ///< why figures are missing ("" if drawn)
  std::string interrupted_note;
  std::string failure_note;

  bool complete() const override { return interrupted_note.empty(); }
  std::string interruption() const override { return interrupted_note; }
  std::string failure() const override { return failure_note; }
  /// The stages write their files as they finish (so that a stopped study keeps them); write()
  /// writes report.md and report.html.
  void write_files() const override;
  nlohmann::json json() const override;
  void report(std::ostream& os) const override;
};

/// Checks the options and the output folder, then runs every stage not already done.
StudyResult run_study(const StudyOptions& options, const RunContext& ctx);

/// The report with every wall time ("<number> s wall") replaced by "- s wall": what two runs of
/// one study on one commit agree on byte for byte.
std::string strip_wall_times(const std::string& report_md);

}  // namespace saunter::app
