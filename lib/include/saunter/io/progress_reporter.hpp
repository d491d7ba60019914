#pragma once
/// Progress of a long job (sweeps, basins, training) as one updating line on a terminal:
/// "label done/total (pct%), elapsed m:ss, ETA m:ss". On a stream that is not a terminal (a log
/// file, a batch job's stderr) the same text as whole lines, at most one every 10 s, and a last one
/// at the end if any was written: a short job stays silent.
#include <chrono>
#include <iosfwd>
#include <mutex>
#include <string>

namespace saunter {

class ProgressReporter {
 public:
  /// How the line is drawn.
  enum class Mode { off, terminal, log };
  /// `total` units of work [>= 0], of which `already_done` were finished before (a resumed job:
  /// they count in done/total but not in the rate behind the ETA). `label` names the units
  /// ("slopes", "cells"). Reports on stderr: a redrawn line on a terminal, log lines otherwise.
  ProgressReporter(long total, std::string label, long already_done = 0);
  /// The same on `out`, drawn as `mode` says (tests, other streams); `log_every`: seconds between
  /// log lines.
  ProgressReporter(long total, std::string label, long already_done, std::ostream& out, Mode mode,
                   double log_every = 10.0);
  /// Terminal mode if `enabled`, off otherwise.
  ProgressReporter(long total, std::string label, long already_done, std::ostream& out, bool enabled)
      : ProgressReporter(total, std::move(label), already_done, out, enabled ? Mode::terminal : Mode::off) {}
  /// Ends the line (finish()).
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// Counts `n` more units done; thread-safe. Redraws at most every 0.2 s (and at the last unit).
  void advance(long n = 1);
  /// Draws the final state and ends the line; later calls do nothing.
  void finish();

  bool enabled() const { return mode_ == Mode::terminal; }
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
  Mode mode_;
  double log_every_;
  bool logged_ = false;
  bool finished_ = false;
  std::size_t last_width_ = 0;
  Clock::time_point start_, last_draw_;
  mutable std::mutex mu_;
};

/// "m:ss" or "h:mm:ss" for a duration in seconds ("?" if negative or not finite).
std::string format_duration(double seconds);

}  // namespace saunter
