#include "saunter/app/study_job.hpp"

#include <filesystem>
#include <functional>
#include <ostream>
#include <regex>
#include <stdexcept>

#include "detail/file_text.hpp"
#include "detail/gnuplot_process.hpp"
#include "detail/study_html.hpp"
#include "detail/study_pipeline.hpp"
#include "detail/study_report.hpp"
#include "detail/study_stages.hpp"
#include "saunter/app/shipped_data.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app {
namespace fs = std::filesystem;

namespace {

// The shipped policy, in the shipped data (installed under share/saunter, or the build tree's link).
fs::path default_policy() { return shipped_data_path("policies/arc-foot-ddpg-per.json"); }

}  // namespace

StudyResult run_study(const StudyOptions& options, const RunContext& ctx) {
  options.validate();
  StudyResult r;
  r.options = options;
  std::string policy = options.policy;
  if (policy.empty()) {
    if (fs::is_regular_file(default_policy())) policy = default_policy().string();
    else ctx.note("study: the shipped policy " + default_policy().string() + " is missing; the study runs without it");
  }
  bool figures = options.figures;
  if (figures && !detail::find_gnuplot()) {
    figures = false;
    r.figures_note = "gnuplot not found: the report has no figures";
    ctx.note("study: " + r.figures_note);
  }
  r.lock_output("out", options.out);
  fs::create_directories(options.out);
  detail::StudyPipeline p(options, ctx, r, figures);
  // The policy's content, not its name, decides whether results made with it can be reused.
  const std::string policy_id = policy.empty() ? "" : std::to_string(std::hash<std::string>{}(detail::file_text(policy)));
  const detail::StudyPlan plan{options, ctx, detail::study_controllers(policy), policy_id};
  if (!detail::run_study_stages(p, plan, r)) return r;
  r.report_md = detail::study_report_md(r, plan.controllers, policy);
  return r;
}

void StudyResult::write_files() const {
  // A stopped study leaves the earlier report as it was; a report is replaced only by a whole one.
  if (!complete()) return;
  if (report_md.empty()) throw std::logic_error("study: a complete study without a report");
  const fs::path root = options.out;
  // The page is made before either file is replaced (reading a figure may fail), then both are renamed into place.
  const std::string html = options.html ? detail::study_html(root, report_md) : "";
  write_file_atomically(root / "report.md", report_md);
  if (!html.empty()) write_file_atomically(root / "report.html", html);
}

nlohmann::json StudyResult::json() const {
  nlohmann::json j;
  j["out"] = options.out;
  j["stages"] = nlohmann::json::array();
  for (const auto& s : stages)
    j["stages"].push_back({{"name", s.name}, {"reused", s.reused}, {"seconds", s.seconds}, {"figures", s.figures},
                           {"rerun_reason", s.rerun_reason}});
  j["report"] = (fs::path(options.out) / "report.md").string();
  if (!figures_note.empty()) j["figures_note"] = figures_note;
  return j;
}

void StudyResult::report(std::ostream& os) const {
  for (const auto& s : stages) {
    os << s.name << ": " << (s.reused ? std::string("reused") : "computed in " + format_g(s.seconds, 3) + " s");
    if (!s.rerun_reason.empty()) os << " (again: " << s.rerun_reason << ")";
    os << "\n";
  }
  if (!figures_note.empty()) os << figures_note << "\n";
  os << "wrote " << (fs::path(options.out) / "report.md").string();
  if (options.html) os << " and " << (fs::path(options.out) / "report.html").string();
  os << "\n";
}

std::string strip_wall_times(const std::string& report_md) {
  static const std::regex wall("[0-9][0-9.]*(e[-+]?[0-9]+)? s wall\\b");
  return std::regex_replace(report_md, wall, "- s wall");
}

}  // namespace saunter::app
