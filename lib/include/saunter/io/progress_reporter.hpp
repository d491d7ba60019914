#pragma once
/// Progress of a long job (sweeps, basins, training) as one updating line on a terminal:
/// "label done/total (pct%), elapsed m:ss, ETA m:ss". Silent unless the stream is a terminal.
#include <chrono>
#include <iosfwd>
#include <mutex>
#include <string>

namespace saunter {

class ProgressReporter {
 public:
  /// `total` units of work [>= 0], of which `already_done` were finished before (a resumed job:
  /// they count in done/total but not in the rate behind the ETA). `label` names the units
  /// ("slopes", "cells"). Reports on stderr when it is a terminal (isatty).
  ProgressReporter(long total, std::string label, long already_done = 0);
  /// The same on `out`, enabled or not as given (tests, other streams).
  ProgressReporter(long total, std::string label, long already_done, std::ostream& out, bool enabled);
  /// Ends the line (finish()).
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// Counts `n` more units done; thread-safe. Redraws at most every 0.2 s (and at the last unit).
  void advance(long n = 1);
  /// Draws the final state and ends the line; later calls do nothing.
  void finish();

  bool enabled() const { return enabled_; }
  long done() const;
  /// The line as it would be drawn now (without the carriage return).
  std::string line() const;

 private:
  using Clock = std::chrono::steady_clock;
  std::string line_locked(Clock::time_point now) const;
  void draw_locked(Clock::time_point now);

  long total_, done_, done_at_start_;
  std::string label_;
  std::ostream* out_;
  bool enabled_;
  bool finished_ = false;
  std::size_t last_width_ = 0;
  Clock::time_point start_, last_draw_;
  mutable std::mutex mu_;
};

/// "m:ss" or "h:mm:ss" for a duration in seconds ("?" if negative or not finite).
std::string format_duration(double seconds);

}  // namespace saunter
