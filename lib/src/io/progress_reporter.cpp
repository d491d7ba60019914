#include "saunter/io/progress_reporter.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace saunter {

std::string format_duration(double seconds) {
  if (!(std::isfinite(seconds) && seconds >= 0.0)) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

ProgressReporter::ProgressReporter(long total, std::string label, long already_done)
    : ProgressReporter(total, std::move(label), already_done, std::cerr,
                       ::isatty(STDERR_FILENO) == 1 ? Mode::terminal : Mode::log) {}

ProgressReporter::ProgressReporter(long total, std::string label, long already_done, std::ostream& out, Mode mode,
                                   double log_every)
    : total_(std::max(0L, total)),
      done_(std::clamp(already_done, 0L, std::max(0L, total))),
      done_at_start_(done_),
      label_(std::move(label)),
      out_(&out),
      mode_(mode),
      log_every_(log_every),
      start_(Clock::now()),
      last_draw_(start_) {
  if (mode_ == Mode::terminal) {
    std::lock_guard<std::mutex> lock(mu_);
    draw_locked(start_);
  }
}

ProgressReporter::~ProgressReporter() { finish(); }

long ProgressReporter::done() const {
  std::lock_guard<std::mutex> lock(mu_);
  return done_;
}

std::string ProgressReporter::line() const {
  std::lock_guard<std::mutex> lock(mu_);
  return line_locked(Clock::now());
}

std::string ProgressReporter::line_locked(Clock::time_point now) const {
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const long new_done = done_ - done_at_start_;
  const double pct = total_ > 0 ? 100.0 * static_cast<double>(done_) / static_cast<double>(total_) : 100.0;
  std::string eta = "?";
  if (done_ >= total_)
    eta = "0:00";
  else if (new_done > 0)
    eta = format_duration(elapsed / static_cast<double>(new_done) * static_cast<double>(total_ - done_));
  char buf[64];
  std::snprintf(buf, sizeof buf, " (%.1f%%), elapsed ", pct);
  return label_ + " " + std::to_string(done_) + "/" + std::to_string(total_) + buf + format_duration(elapsed) +
         ", ETA " + eta;
}

void ProgressReporter::draw_locked(Clock::time_point now) {
  if (mode_ == Mode::log) {
    *out_ << line_locked(now) << '\n' << std::flush;
    last_draw_ = now;
    logged_ = true;
    return;
  }
  std::string s = line_locked(now);
  // Pad over the previous line's tail: it may have been longer.
  const std::size_t width = s.size();
  if (width < last_width_) s.append(last_width_ - width, ' ');
  last_width_ = width;
  *out_ << '\r' << s << std::flush;
  last_draw_ = now;
}

void ProgressReporter::advance(long n) {
  std::lock_guard<std::mutex> lock(mu_);
  done_ = std::min(total_, done_ + std::max(0L, n));
  if (mode_ == Mode::off || finished_) return;
  const auto now = Clock::now();
  if (mode_ == Mode::log) {
    if (now - last_draw_ >= std::chrono::duration<double>(log_every_)) draw_locked(now);
    return;
  }
  if (done_ >= total_ || now - last_draw_ >= std::chrono::milliseconds(200)) draw_locked(now);
}

void ProgressReporter::finish() {
  std::lock_guard<std::mutex> lock(mu_);
  if (finished_) return;
  finished_ = true;
  if (mode_ == Mode::off || (mode_ == Mode::log && !logged_)) return;
  draw_locked(Clock::now());
  if (mode_ == Mode::terminal) *out_ << '\n' << std::flush;
}

}  // namespace saunter
