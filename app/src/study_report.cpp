#include <algorithm>
#include <filesystem>
#include <sstream>

#include "detail/study_report.hpp"

namespace saunter::app::detail {
namespace fs = std::filesystem;

std::vector<StudyController> study_controllers(const std::string& policy) {
  std::vector<StudyController> c{{"passive", "passive"}, {"energy-best", "energy-best"}};
  if (!policy.empty()) c.push_back({"policy", "policy:" + policy});
  return c;
}

void md_figures(std::ostream& md, const StudyStage& s, const std::string& caption) {
  for (const auto& f : s.figures) md << "![" << caption << "](" << f << ")\n\n";
}

const StudyStage* find_stage(const StudyResult& r, const std::string& name) {
  for (const auto& s : r.stages)
    if (s.name == name) return &s;
  return nullptr;
}

std::string label_of(const std::string& controller) { return controller.rfind("policy:", 0) == 0 ? "policy" : controller; }

std::string interval(double lo, double hi, int digits) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "[" + std::string inlined.
  std::string s = "[";
  s += num(lo, digits);
  s += ", ";
  s += num(hi, digits);
  s += "]";
  return s;
}

std::string count(double v) {
  if (std::isinf(v)) return "not reached";
  return std::isfinite(v) ? std::to_string(std::llround(v)) : std::string("-");
}

std::string study_report_md(const StudyResult& r, const std::vector<StudyController>& cs, const std::string& pol) {
  std::ostringstream md;
  md << "# saunter study\n\n";
  md << "The seed paper's study of the arc-foot biped, reproduced by `saunter study`"
     << ". Every number below is read from the CSV files beside this report; "
     << "each stage's folder holds its CSVs, their meta.json, its figures with their gnuplot scripts, and the "
     << "stage.json that lets a later run reuse it.\n\n";
  if (!r.figures_note.empty()) md << "Note: " << r.figures_note << ".\n\n";
  md << "Controllers: passive; energy-best (energy shaping, gain tuned per slope: the fair baseline)";
  if (!pol.empty()) md << "; policy (`" << fs::path(pol).filename().string() << "`, the shipped learned policy)";
  md << ".\n\n";
  if (const TerrainSettings& t = r.options.terrain; !t.flat())
    md << "Ground: rough, `" << t.terrain << "` (terrain seed " << t.terrain_seed << ", preview " << t.preview
       << "; each stage's own slope is the mean unless the terrain gives one), under the Table 3 walks, the basins "
          "at a and b (cells labelled by survival: walking all their steps or fell; no attractors), the comparison's "
          "walks and the learning study's training and evaluation. The continuation, orbit diagram, basin sweep and "
          "design maps are of flat ground by what they compute; section 6 sets its own roughness.\n\n";
  md << "| stage | this run |\n|---|---|\n";
  for (const auto& s : r.stages) {
    md << "| " << s.name << " | " << (s.reused ? std::string("reused") : "computed, " + format_g(s.seconds, 3) + " s wall");
    if (!s.rerun_reason.empty()) md << " (again: " << s.rerun_reason << ")";
    md << " |\n";
  }
  md << "\n";
  StudyFindings f;
  section_gait(md, r, f);
  section_walks(md, r, cs, f);
  section_basins(md, r, cs, f);
  section_sweep(md, r, cs, f);
  section_compare(md, r, f);
  section_learning(md, r, f);
  section_terrain(md, r, cs, f);
  section_claims(md, r, f, !pol.empty());
  section_design(md, r);
  return md.str();
}

}  // namespace saunter::app::detail
