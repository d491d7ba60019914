#pragma once
/// The rules every resumable job follows, in one place: a resumed run needs its checkpoint (the
/// job then checks that it was made with the same parameters); a fresh run never overwrites the
/// checkpoint of an interrupted one; an interrupted run says what it kept and how to go on.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "saunter/app/run_context.hpp"

namespace saunter::app {

class ResumableRun {
 public:
  /// `out_field`, `out`: the option and the output the checkpoint belongs to; `checkpoint`: the
  /// checkpoint's (main) file; `exists`: whether a checkpoint is there now. Throws OptionError on
  /// "resume" when resuming without a checkpoint, and on `out_field` when a checkpoint exists but
  /// the run does not resume.
  ResumableRun(const RunContext& ctx, std::string out_field, std::filesystem::path out, std::filesystem::path checkpoint,
               bool exists);

  bool resuming() const { return resuming_; }
  const std::filesystem::path& checkpoint() const { return checkpoint_; }
  /// "interrupted: <done>, kept in <checkpoint>; to resume, run:\n  <hint>".
  std::string interruption(const std::string& done) const;
  /// The description a checkpoint keeps beside its rows: the `parameters` a resuming run must
  /// match, and the command line, version and output that made it.
  nlohmann::json description(const nlohmann::json& parameters) const;

 private:
  bool resuming_;
  std::filesystem::path out_, checkpoint_;
  std::string hint_, command_line_;
};

}  // namespace saunter::app
