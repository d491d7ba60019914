#include "detail/study_pipeline.hpp"

#include <chrono>
#include <optional>

#include "detail/file_text.hpp"
#include "saunter/app/plot_job.hpp"
#include "saunter/util/atomic_file.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/io_error.hpp"
#include "saunter/util/binary_codec.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app::detail {
namespace fs = std::filesystem;

namespace {

// Every file of a stage's folder but its records and temporaries, by its path relative to the
// study's folder, with the FNV-1a 64 checksum of its bytes.
nlohmann::json stage_files(const fs::path& out, const fs::path& dir) {
  nlohmann::json files = nlohmann::json::object();
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name == "stage.json" || name == "stage.started.json" ||
        name.find(".tmp") != std::string::npos)
      continue;
    files[fs::relative(e.path(), out).generic_string()] = fnv1a64_hex(file_text(e.path()));
  }
  return files;
}

// "" if every file `record` names is there with its checksum, else what is not.
std::string files_differ(const nlohmann::json& record, const fs::path& out) {
  if (!record.contains("files")) return "its stage.json records no checksums of its files";
  for (const auto& [rel, sum] : record.at("files").items()) {
    const fs::path f = out / rel;
    if (!fs::is_regular_file(f)) return rel + " is missing";
    if (fnv1a64_hex(file_text(f)) != sum.get<std::string>()) return rel + " was changed after the stage wrote it";
  }
  for (const auto& f : record.at("outputs"))
    if (!fs::exists(out / f.get<std::string>())) return f.get<std::string>() + " is missing";
  return "";
}

}  // namespace

bool StudyPipeline::reuse(StudyStageRun& s, const fs::path& record) {
  if (!fs::exists(record)) return false;
  try {
    const auto j = nlohmann::json::parse(file_text(record));
    if (j.at("identity") != s.identity) return false;
    if (std::string why = files_differ(j, o_.out); !why.empty()) {
      // Never report a file the stage did not write: it runs again, from an empty folder.
      s.files_changed = true;
      s.info.rerun_reason = why;
      ctx_.note("study: " + s.info.name + ": " + why + "; the stage runs again");
      return false;
    }
    s.info.reused = true;
    for (const auto& f : j.at("figures")) s.info.figures.push_back(f.get<std::string>());
    ctx_.note("study: " + s.info.name + ": reused (same options, files as written)");
    r_.stages.push_back(s.info);
    return true;
  } catch (const std::exception&) {
    // An unreadable record is no record: the stage runs again.
  }
  return false;
}

void StudyPipeline::begin(const StudyStageRun& s, const fs::path& record, const fs::path& started) {
  // The identity this folder's files were made with: finished (stage.json) or begun (stage.started.json).
  std::optional<nlohmann::json> previous;
  for (const fs::path& f : {record, started}) {
    if (previous || !fs::exists(f)) continue;
    try {
      previous = nlohmann::json::parse(file_text(f)).at("identity");
    } catch (const std::exception&) {
      // An unreadable record is no record.
    }
  }
  // Files made with other options (a checkpoint, a learning run) would be refused by the job or
  // mixed into this run's outputs: the stage starts from an empty folder. Files made with these
  // options are kept, so that a stopped job resumes from its checkpoint.
  if ((s.files_changed || (previous && *previous != s.identity)) && fs::is_directory(s.dir)) {
    ctx_.note("study: " + s.info.name + ": " + (s.files_changed ? "files changed" : "options changed") +
              ", its earlier files are removed");
    for (const auto& e : fs::directory_iterator(s.dir)) fs::remove_all(e.path());
  }
  fs::create_directories(s.dir);
  // A stale record would vouch for outputs about to change; it is written again at the end.
  fs::remove(record);
  write_file_atomically(started, nlohmann::json{{"stage", s.info.name}, {"identity", s.identity}}.dump(1) + "\n");
}

bool StudyPipeline::stage(const std::string& name, nlohmann::json identity,
                          const std::function<bool(StudyStageRun&)>& body) {
  StudyStageRun s;
  s.info.name = name;
  s.dir = fs::path(o_.out) / name;
  identity["figures"] = figures_;
  s.identity = identity;
  const fs::path record = s.dir / "stage.json", started = s.dir / "stage.started.json";
  ctx_.boundary("before stage " + name);
  if (ctx_.stop_requested()) return false;  // not begun: the next run starts it
  if (reuse(s, record)) return true;
  begin(s, record, started);
  const auto t0 = std::chrono::steady_clock::now();
  outputs_.clear();
  try {
    if (!body(s)) return false;
  } catch (const OptionError& e) {
    // The study's own options were checked before any stage ran: what a stage's job refuses now
    // is the room its files need (a disk that filled up), not a flag the user gave. Exit 1, named
    // by the stage's folder; the stages before it are finished and kept.
    throw IoError(s.dir, "stage " + name + " could not run: " + e.reason() +
                             " (the stages before it are kept: make room and run the same study again)");
  }
  s.info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j;
  j["stage"] = name;
  j["identity"] = identity;
  j["outputs"] = outputs_;
  j["figures"] = s.info.figures;
  j["files"] = stage_files(o_.out, s.dir);
  write_file_atomically(record, j.dump(1) + "\n");
  fs::remove(started);
  ctx_.note("study: " + name + ": done in " + format_g(s.info.seconds, 3) + " s");
  r_.stages.push_back(s.info);
  return true;
}

std::string StudyPipeline::output(const StudyStageRun& s, const std::string& file) {
  const std::string rel = (fs::path(s.info.name) / file).string();
  outputs_.push_back(rel);
  return (s.dir / file).string();
}

void StudyPipeline::figure(StudyStageRun& s, const std::string& csv, const std::string& png) {
  if (!figures_) return;
  PlotOptions p;
  p.input = (s.dir / csv).string();
  p.out = output(s, png);
  run_plot(p, ctx_).write();
  s.info.figures.push_back((fs::path(s.info.name) / png).string());
}

RunContext StudyPipeline::job_context(const fs::path& checkpoint_of) const {
  RunContext c = ctx_;
  // A study stopped inside a resumable job left its checkpoint: going on from it is the resume.
  c.resume = fs::exists(checkpoint_of.string() + ".partial");
  c.resume_hint = "run the same study again";
  return c;
}

bool StudyPipeline::kept(const JobResult& r) {
  // The job's outputs were the stage's last ones named.
  ctx_.boundary("after the job of " + (outputs_.empty() ? std::string("a stage") : outputs_.back()));
  if (r.complete()) return true;
  // The job's note ends with its own resume line, which for a job of the study is the study's.
  std::string done = r.interruption();
  if (const auto at = done.find("; to resume, run:"); at != std::string::npos) done.resize(at);
  r_.interrupted_note = "study stopped (" + done + "); " + resume_line();
  return false;
}

void StudyPipeline::after_job(const StudyStageRun& s, const std::string& what) {
  ctx_.boundary("after job " + s.info.name + "/" + what);
}

std::string StudyPipeline::resume_line() const {
  if (ctx_.command_line.empty()) return "run the same study again to go on";
  return "to go on, run:\n  " + ctx_.command_line;
}

}  // namespace saunter::app::detail
