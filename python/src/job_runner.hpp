#pragma once
// Running a job from Python: the job runs on a worker thread with the GIL released, while the
// calling thread watches, because only the main thread sees Ctrl-C (PyErr_CheckSignals) and a
// Python callback must run where Python code may run. Every tenth of a second the calling thread
// takes the GIL, checks for signals, calls the progress callback and passes the job's notes on; a
// KeyboardInterrupt (or an exception in the callback) sets RunContext::stop, the job stops between
// units of work as it does on the CLI's Ctrl-C, and the exception is raised once it has returned.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common.hpp"
#include "saunter/app/job_result.hpp"
#include "saunter/app/run_context.hpp"

namespace saunter::python {

/// A directory of its own under the system's temporary directory, removed with everything in it
/// when the object goes. Jobs called without `out` write their checkpoints there, so that a
/// Python call leaves no file behind unless it is asked to.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// How one job call runs, besides its options.
struct RunSettings {
  py::object progress = py::none();  ///< progress(done, total, unit), or None
  int threads = 0;
  bool resume = false;
  std::string command_line;  ///< recorded in meta.json: the Python call
  std::string resume_hint;
  const NameMap* names = nullptr;  ///< for OptionError messages
  /// Called on the calling thread with the GIL at each look (e.g. to pass a training run's new
  /// learning-curve rows to a Python callback); a Python exception from it stops the job.
  std::function<void()> poll;
};

/// Runs `body(ctx)` as described above (more than once: a job, then its writing). C++ exceptions
/// of the body are raised as Python exceptions (rethrow_as_python with settings.names), except one
/// that ends a body this run interrupted. If a Python exception stopped the job, returns with
/// interrupted() true; the caller raises it with raise_interruption().
class JobRunner {
 public:
  explicit JobRunner(RunSettings settings);
  ~JobRunner();
  void run(const std::function<void(const app::RunContext&)>& body);
  bool interrupted() const { return interruption_ != nullptr; }
  /// Raises the exception that stopped the job; for a KeyboardInterrupt its message says what the
  /// job kept (`note`), and `partial` (the incomplete result) is attached as its attribute `result`.
  [[noreturn]] void raise_interruption(const std::string& note, py::object partial);

 private:
  RunSettings settings_;
  std::unique_ptr<py::error_already_set> interruption_;
};

/// The shell-like text of a Python call for meta.json: "saunter.basin(init='a', cells=100)".
std::string call_text(const std::string& function, const py::args& args, const py::kwargs& kw);


}  // namespace saunter::python
