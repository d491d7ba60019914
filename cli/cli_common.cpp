#include "cli_common.hpp"

#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>

#include "saunter/io/progress_reporter.hpp"
#include "process_group.hpp"
#include "sigint_guard.hpp"

namespace saunter::cli {
namespace {

std::string g_command_line;

std::string quote(const std::string& a) {
  if (!a.empty() && a.find_first_of(" \t\n'\"\\$`*?[]{}()<>|&;!#~") == std::string::npos) return a;
  std::string q = "'";
  for (char ch : a) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// Progress of each phase as one updating line on stderr (silent unless it is a terminal).
class TerminalProgress final : public app::ProgressSink {
 public:
  void begin(long total, const std::string& unit, long done) override {
    reporter_ = std::make_unique<ProgressReporter>(total, unit, done);
  }
  void advance(long n) override {
    if (reporter_) reporter_->advance(n);
  }
  void end() override {
    if (reporter_) reporter_->finish();
    reporter_.reset();
  }

 private:
  std::unique_ptr<ProgressReporter> reporter_;
};

// The test hook SAUNTER_TEST_SIGNAL_AT=N[:TERM]: the process sends itself SIGINT (SIGTERM) at the
// Nth boundary between two jobs or stages of a study (RunContext::at_boundary), so that a test
// reaches each such moment deterministically; it says on stderr which moment that was.
std::function<void(const std::string&)> test_signal_hook() {
  const char* env = std::getenv("SAUNTER_TEST_SIGNAL_AT");
  if (!env || !*env) return {};
  char* end = nullptr;
  const long at = std::strtol(env, &end, 10);
  const int sig = std::string(end) == ":TERM" ? SIGTERM : SIGINT;
  auto seen = std::make_shared<long>(0);
  return [at, sig, seen](const std::string& moment) {
    if (++*seen != at) return;
    std::cerr << "saunter: test hook: " << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << " at boundary " << at << ", "
              << moment << "\n";
    std::raise(sig);
  };
}

}  // namespace

std::string flag_name(const CLI::App& sub, const Command& cmd, const std::string& field) {
  if (field.empty() || field[0] == '-') return field;
  if (auto it = cmd.flag_of.find(field); it != cmd.flag_of.end()) return it->second;
  std::string flag = "--" + field;
  for (char& c : flag)
    if (c == '_') c = '-';
  return sub.get_option_no_throw(flag) ? flag : field;
}

std::string command_line() { return g_command_line; }

void set_command_line(int argc, char** argv) {
  // The program as users call it, not the path it was run from (which differs between machines).
  g_command_line = "saunter";
  for (int i = 1; i < argc; ++i) g_command_line += " " + quote(argv[i]);
}

struct Session::Impl {
  std::optional<SigintGuard> sigint;
  TerminalProgress progress;
};

Session::Session(int threads, bool resume, bool interruptible) : impl_(std::make_unique<Impl>()) {
  if (interruptible) {
    impl_->sigint.emplace();
    ctx_.stop = impl_->sigint->flag();
  }
  ctx_.progress = &impl_->progress;
  ctx_.threads = threads;
  ctx_.resume = resume;
  ctx_.command_line = command_line();
  ctx_.resume_hint = command_line() + (resume ? "" : " --resume");
  ctx_.log = [](const std::string& line) { std::cerr << line << "\n"; };
  if (interruptible) ctx_.at_boundary = test_signal_hook();
  ctx_.distributor = current_distributor();
  if (!ctx_.writes()) {
    // Another MPI rank: silent, and stopped only by rank 0 (which sees the signal and stops handing
    // out work); a stop of its own would cut short what rank 0 expects it to compute.
    ctx_.stop = nullptr;
    ctx_.progress = nullptr;
    ctx_.log = {};
  }
}

Session::~Session() = default;

int finish(const app::JobResult& r, bool json) {
  if (ItemDistributor* d = current_distributor(); d && !d->gathers()) return 0;  // rank 0 writes and reports
  if (const std::string why = r.failure(); !why.empty()) {
    std::cerr << "saunter: no result: " << why << "\n";
    return kExitNoResult;
  }
  r.write();
  if (r.complete() || r.reports_when_incomplete()) {
    if (json) std::cout << r.json().dump(2) << "\n";
    else r.report(std::cout);
  }
  if (r.complete()) return 0;
  std::cerr << "saunter: " << r.interruption() << "\n";
  return kExitInterrupted;
}

std::string nonsense_value(const CLI::App& sub) {
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0 || opt->get_type_size_max() == 0) continue;  // not given, or a plain flag
    const std::string name = opt->get_name();
    for (const std::string& v : opt->results()) {
      if (v.empty()) return name + ": an empty value; give one or leave the flag out";
      const bool seed = name.size() >= 4 && name.compare(name.size() - 4, 4, "seed") == 0;
      if (seed && v.find('-') != std::string::npos) return name + " " + v + ": must be >= 0";
      // No quantity of saunter is infinite or NaN: refused here once, for every number flag.
      const std::string type = opt->get_type_name();
      if (type.rfind("FLOAT", 0) == 0 || type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0) {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end != v.c_str() && !std::isfinite(x)) return name + " " + v + ": must be a finite number";
      }
    }
  }
  return {};
}

}  // namespace saunter::cli
