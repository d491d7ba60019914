#include "saunter/app/resumable_run.hpp"

#include <filesystem>

#include "saunter/io/run_metadata.hpp"
#include "saunter/util/option_error.hpp"

namespace saunter::app {

ResumableRun::ResumableRun(const RunContext& ctx, std::string out_field, std::filesystem::path out,
                           std::filesystem::path checkpoint, bool exists)
    : resuming_(ctx.resume),
      out_(std::move(out)),
      checkpoint_(std::move(checkpoint)),
      hint_(ctx.resume_hint),
      command_line_(ctx.command_line) {
  const std::string p = checkpoint_.string();
  if (ctx.resume && !exists) throw OptionError("resume", "", "no checkpoint to resume: " + p + " does not exist");
  if (!ctx.resume && exists)
    throw OptionError(out_field, out_.string(),
                      "an interrupted run left " + p + "; add {resume} to continue it, or delete " + p + "* to start over");
}

std::string ResumableRun::interruption(const std::string& done) const {
  // Stopped before the first piece of work finished: no checkpoint, so --resume would be refused.
  std::error_code ec;
  if (!std::filesystem::exists(checkpoint_, ec))
    return "interrupted: " + done + ", nothing to keep; run the same command again to start over";
  return "interrupted: " + done + ", kept in " + checkpoint_.string() + "; to resume, run:\n  " + hint_;
}

nlohmann::json ResumableRun::description(const nlohmann::json& parameters) const {
  return {{"parameters", parameters},
          {"command_line", command_line_},
          {"version", saunter_version()},
          {"out", out_.string()}};
}

}  // namespace saunter::app
