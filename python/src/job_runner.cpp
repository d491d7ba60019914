#include "job_runner.hpp"

#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#include "saunter/app/progress_sink.hpp"

namespace saunter::python {
namespace {

// What the worker reports, read by the watching thread: the phase in progress and the phases that
// ended since the last look (each reported once more, with its final count).
class ProgressState final : public app::ProgressSink {
 public:
  struct Snapshot {
    long done = 0, total = 0;
    std::string unit;
  };

  void begin(long total, const std::string& unit, long done) override {
    std::lock_guard lock(mu_);
    current_ = {done, total, unit};
    active_ = true;
    done_.store(done);
    changed_ = true;
  }
  void advance(long n) override {
    done_.fetch_add(n);
    changed_.store(true);
  }
  void end() override {
    std::lock_guard lock(mu_);
    if (!active_) return;
    current_.done = done_.load();
    ended_.push_back(current_);
    active_ = false;
  }

  /// Phases to report now: the ended ones, then the current one if it moved.
  std::vector<Snapshot> take() {
    std::lock_guard lock(mu_);
    std::vector<Snapshot> out;
    out.swap(ended_);
    if (active_ && changed_.exchange(false)) {
      Snapshot s = current_;
      s.done = done_.load();
      out.push_back(s);
    }
    return out;
  }

 private:
  std::mutex mu_;
  Snapshot current_;
  bool active_ = false;
  std::atomic<long> done_{0};
  std::atomic<bool> changed_{false};
  std::vector<Snapshot> ended_;
};

std::string py_repr(py::handle h) {
  std::string r = py::repr(h).cast<std::string>();
  // A long array would make an unreadable meta.json; its shape is what a reader can use.
  if (r.size() > 200) r = r.substr(0, 197) + "...";
  return r;
}

}  // namespace

ScratchDir::ScratchDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "saunter-python-XXXXXX").string();
  if (!mkdtemp(tmpl.data()))
    throw std::system_error(errno, std::generic_category(), "cannot make a temporary directory in " +
                                                               std::filesystem::temp_directory_path().string());
  path_ = tmpl;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);  // a failure leaves a stray directory in /tmp: not worth an exception
}

std::string call_text(const std::string& function, const py::args& args, const py::kwargs& kw) {
  std::string s = "saunter." + function + "(";
  bool first = true;
  for (auto a : args) {
    s += (first ? "" : ", ") + py_repr(a);
    first = false;
  }
  for (auto item : kw) {
    const std::string key = item.first.cast<std::string>();
    if (key == "progress") continue;  // a function's repr says nothing about the numbers
    s += (first ? "" : ", ") + key + "=" + py_repr(item.second);
    first = false;
  }
  return s + ")";
}

JobRunner::JobRunner(RunSettings settings) : settings_(std::move(settings)) {}

JobRunner::~JobRunner() {
  // The error object holds Python references: drop it under the GIL (the caller holds it).
  interruption_.reset();
}

void JobRunner::run(const std::function<void(const app::RunContext&)>& body) {
  std::atomic<bool> stop{false};
  const bool interrupted_before = interrupted();
  ProgressState progress;
  std::mutex mu;
  std::condition_variable cv;
  bool finished = false;
  std::exception_ptr failure;
  std::vector<std::string> notes;

  app::RunContext ctx;
  ctx.stop = &stop;
  ctx.progress = settings_.progress.is_none() ? nullptr : &progress;
  ctx.threads = settings_.threads;
  ctx.resume = settings_.resume;
  ctx.command_line = settings_.command_line;
  if (!settings_.resume_hint.empty()) ctx.resume_hint = settings_.resume_hint;
  ctx.log = [&](const std::string& line) {
    std::lock_guard lock(mu);
    notes.push_back(line);
  };

  std::thread worker;
  {
    py::gil_scoped_release nogil;
    worker = std::thread([&] {
      try {
        body(ctx);
      } catch (...) {
        failure = std::current_exception();
      }
      {
        std::lock_guard lock(mu);
        finished = true;
      }
      cv.notify_all();
    });
  }

  // Whatever happens below, the worker uses this frame's locals: it must be told to stop and be
  // joined before they go (with the GIL released, since a Python controller in it may need the GIL).
  struct Joiner {
    std::thread& t;
    std::atomic<bool>& stop;
    ~Joiner() {
      if (!t.joinable()) return;
      stop = true;
      py::gil_scoped_release nogil;
      t.join();
    }
  } joiner{worker, stop};

  py::object logger = py::module_::import("logging").attr("getLogger")("saunter");
  const auto deliver = [&] {
    std::vector<std::string> lines;
    {
      std::lock_guard lock(mu);
      lines.swap(notes);
    }
    for (const auto& l : lines) logger.attr("info")(l);
    if (!settings_.progress.is_none() && !interruption_) {
      for (const auto& s : progress.take()) {
        try {
          settings_.progress(s.done, s.total, s.unit);
        } catch (py::error_already_set& e) {
          interruption_ = std::make_unique<py::error_already_set>(std::move(e));
          stop = true;
          break;
        }
      }
    }
    if (settings_.poll && !interruption_) {
      try {
        settings_.poll();
      } catch (py::error_already_set& e) {
        interruption_ = std::make_unique<py::error_already_set>(std::move(e));
        stop = true;
      }
    }
    if (!interruption_ && PyErr_CheckSignals() != 0) {
      interruption_ = std::make_unique<py::error_already_set>();  // fetches the KeyboardInterrupt
      stop = true;
    }
  };

  bool done = false;
  while (!done) {
    {
      py::gil_scoped_release nogil;
      std::unique_lock lock(mu);
      done = cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return finished; });
    }
    deliver();
  }
  {
    py::gil_scoped_release nogil;
    worker.join();
  }
  // A body stopped by this run's interruption may end in an exception saying so (a figure not
  // written): the interruption is what the caller raises.
  if (failure && (interrupted_before || !interrupted())) {
    try {
      std::rethrow_exception(failure);
    } catch (...) {
      static const NameMap none;
      rethrow_as_python(settings_.names ? *settings_.names : none);
    }
  }
}

void JobRunner::raise_interruption(const std::string& note, py::object partial) {
  py::error_already_set e = std::move(*interruption_);
  interruption_.reset();
  if (e.matches(PyExc_KeyboardInterrupt)) {
    py::object ki = py::reinterpret_borrow<py::object>(PyExc_KeyboardInterrupt)(note.empty() ? "stopped" : note);
    ki.attr("result") = partial;
    PyErr_SetObject(PyExc_KeyboardInterrupt, ki.ptr());
    throw py::error_already_set();
  }
  e.restore();
  throw py::error_already_set();
}

}  // namespace saunter::python
