#pragma once
// The study's report.md: its sections, each reading its numbers from the stage's CSVs, and what
// they find, which the claims table (section 7) judges.
#include <cmath>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "csv_table.hpp"
#include "saunter/app/learning_statistics.hpp"
#include "saunter/app/study_job.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app::detail {

/// A controller of the study: its label in file names and tables, and its spec.
struct StudyController {
  std::string label, spec;
};

/// passive, energy-best and (with a policy file) the policy.
std::vector<StudyController> study_controllers(const std::string& policy);

// What the sections read from the CSVs and the claims table (section 7) judges.
struct StudyFindings {
  // 1. stable intervals of the passive period-1 gait, the highest walking slope of the orbit diagram
  std::vector<std::pair<double, double>> passive_stable;
  double last_walk = NAN;
  // 2. per "state/controller": the step it settled at (-1: did not settle), or the fall
  std::map<std::string, long> settle;
  std::map<std::string, bool> fell;
  // 3. per "state/controller": the share of cells converging to an attractor; per controller:
  // the mean of that share over the sweep's slopes and the slopes with a non-empty basin
  std::map<std::string, double> basin_share;
  std::map<std::string, double> sweep_mean;
  std::map<std::string, std::pair<double, double>> sweep_range;
  // 4. per controller label: the stable slope range of the comparison
  std::map<std::string, std::pair<double, double>> stable_range;
  // 5. the presets trained (in the study's order) and the statistics over their seeds
  std::vector<std::string> learning;
  LearningStatistics learning_stats;
  bool have_learning = false;
  // 5. the same on the rough task (empty when the stage was left out)
  std::vector<std::string> learning_rough;
  LearningStatistics learning_rough_stats;
  // 6. per (state, roughness) point: each controller label's Monte Carlo MFPT and its interval
  // (mfpt inf when no walk fell)
  struct Mfpt {
    double mfpt = NAN, lo = NAN, hi = NAN;
  };
  struct TerrainPoint {
    std::string state;
    double sd = NAN;
    std::vector<std::pair<std::string, Mfpt>> by_controller;  // in the study's controller order
  };
  std::vector<TerrainPoint> terrain;
};

// ---- the sections' shared vocabulary ----
inline std::string num(double v, int digits = 4) { return std::isfinite(v) ? format_g(v, digits) : std::string("-"); }
inline double numd(const CsvTable& t, std::size_t i, const std::string& c) { return t.number(i, c).value_or(NAN); }
/// The figures of a stage as Markdown images.
void md_figures(std::ostream& md, const StudyStage& s, const std::string& caption);
const StudyStage* find_stage(const StudyResult& r, const std::string& name);
/// "policy" for any policy:FILE, else the controller spec itself.
std::string label_of(const std::string& controller);
/// "[lo, hi]" with `digits` significant digits.
std::string interval(double lo, double hi, int digits = 4);
/// A count of updates or steps: "not reached" for inf, "-" for NaN.
std::string count(double v);

// ---- the sections, in the report's order ----
void section_gait(std::ostream& md, const StudyResult& r, StudyFindings& f);
void section_walks(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f);
void section_basins(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f);
void section_sweep(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f);
void section_compare(std::ostream& md, const StudyResult& r, StudyFindings& f);
void section_learning(std::ostream& md, const StudyResult& r, StudyFindings& f);
void section_terrain(std::ostream& md, const StudyResult& r, const std::vector<StudyController>& cs, StudyFindings& f);
void section_claims(std::ostream& md, const StudyResult& r, const StudyFindings& f, bool policy);
void section_design(std::ostream& md, const StudyResult& r);

/// The whole report.md of a finished study: the preface, the stage table and every section.
std::string study_report_md(const StudyResult& r, const std::vector<StudyController>& cs, const std::string& policy);

}  // namespace saunter::app::detail
