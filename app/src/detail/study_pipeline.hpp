#pragma once
// The study's stage runner: each stage in its own folder under out, skipped when its record
// (stage.json) shows the same options and every file the stage wrote, each with its checksum.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/app/job_result.hpp"
#include "saunter/app/run_context.hpp"
#include "saunter/app/study_job.hpp"

namespace saunter::app::detail {

/// One stage while it runs: what the result records of it, its folder and the options that made it.
struct StudyStageRun {
  StudyStage info;
  std::filesystem::path dir;
  nlohmann::json identity;
  bool files_changed = false;  ///< stage.json has these options, but its files are not the ones it wrote
};

class StudyPipeline {
 public:
  StudyPipeline(const StudyOptions& o, const RunContext& ctx, StudyResult& r, bool figures)
      : o_(o), ctx_(ctx), r_(r), figures_(figures) {}

  /// Runs `body` in <out>/<name>/ unless its stage.json records the same identity and every file
  /// of the folder it records is there with the checksum it records. `body` returns false if a job was stopped.
  bool stage(const std::string& name, nlohmann::json identity, const std::function<bool(StudyStageRun&)>& body);

  /// Records a file of the stage (relative to out) as an output.
  std::string output(const StudyStageRun& s, const std::string& file);

  /// The standard figure of a CSV of the stage, drawn by the plot job.
  void figure(StudyStageRun& s, const std::string& csv, const std::string& png);

  RunContext job_context(const std::filesystem::path& checkpoint_of) const;

  /// Whether the job `r` finished; if not, the study's interruption note says what it kept. Either
  /// way a boundary of the study (RunContext::boundary) follows the job.
  bool kept(const JobResult& r);
  /// A boundary after a job of stage `s` that was not stopped (its files written).
  void after_job(const StudyStageRun& s, const std::string& what);

  /// How a person goes on after a stop: the study's command line again (it has no --resume).
  std::string resume_line() const;

 private:
  /// Whether the stage's record vouches for its outputs; if so it is recorded as reused.
  bool reuse(StudyStageRun& s, const std::filesystem::path& record);
  /// Empties the stage's folder if it was begun with other options, and marks it begun with these.
  void begin(const StudyStageRun& s, const std::filesystem::path& record, const std::filesystem::path& started);

  const StudyOptions& o_;
  const RunContext& ctx_;
  StudyResult& r_;
  bool figures_;
  std::vector<std::string> outputs_;
};

}  // namespace saunter::app::detail
