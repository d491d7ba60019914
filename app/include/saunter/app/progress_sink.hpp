#pragma once
/// Where a job reports how far it has come. The CLI draws a line on a terminal, Python calls a
/// callback, a library user may pass nothing (silence).
#include <string>

namespace saunter::app {

class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  /// A phase of `total` units named `unit` ("cells", "slopes", "cases") begins; `done` of them were
  /// finished before (a resumed job).
  virtual void begin(long total, const std::string& unit, long done) = 0;
  /// `n` more units are done. Called from worker threads: must be thread-safe.
  virtual void advance(long n) = 0;
  /// The phase is over.
  virtual void end() = 0;
};

/// One phase on a sink that may be null; ends the phase when it goes out of scope.
class ScopedProgress {
 public:
  ScopedProgress(ProgressSink* sink, long total, const std::string& unit, long done = 0) : sink_(sink) {
    if (sink_) sink_->begin(total, unit, done);
  }
  ~ScopedProgress() { end(); }
  ScopedProgress(const ScopedProgress&) = delete;
  ScopedProgress& operator=(const ScopedProgress&) = delete;
  void advance(long n = 1) {
    if (sink_) sink_->advance(n);
  }
  void end() {
    if (sink_) sink_->end();
    sink_ = nullptr;
  }

 private:
  ProgressSink* sink_;
};

}  // namespace saunter::app
