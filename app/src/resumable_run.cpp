#include "saunter/app/resumable_run.hpp"

#include "saunter/util/option_error.hpp"

namespace saunter::app {

ResumableRun::ResumableRun(const RunContext& ctx, std::string out_field, std::filesystem::path out,
                           std::filesystem::path checkpoint, bool exists)
    : resuming_(ctx.resume), checkpoint_(std::move(checkpoint)), hint_(ctx.resume_hint) {
  const std::string p = checkpoint_.string();
  if (ctx.resume && !exists) throw OptionError("resume", "", "no checkpoint to resume: " + p + " does not exist");
  if (!ctx.resume && exists)
    throw OptionError(out_field, out.string(),
                      "an interrupted run left " + p + "; add {resume} to continue it, or delete " + p + "* to start over");
}

std::string ResumableRun::interruption(const std::string& done) const {
  return "interrupted: " + done + ", kept in " + checkpoint_.string() + "; to resume, run:\n  " + hint_;
}

}  // namespace saunter::app
