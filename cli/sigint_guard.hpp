#pragma once
// Ctrl-C for long commands: the first SIGINT (or SIGTERM, which batch systems such as Slurm send at
// a time limit) sets a flag the run polls (finished work is kept in the checkpoint), a second one
// ends the process at once.
#include <atomic>
#include <csignal>

namespace saunter::cli {

inline std::atomic<bool>& sigint_flag() {
  static std::atomic<bool> flag{false};
  static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs a lock-free flag");
  return flag;
}

/// Installs the handler for the lifetime of the object; a job started with SIGINT ignored (a
/// background job of a script) keeps it ignored.
class SigintGuard {
 public:
  SigintGuard() {
    sigint_flag().store(false);
    struct sigaction sa {};
    sa.sa_handler = &SigintGuard::on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_);
    if (old_.sa_handler == SIG_IGN) sigaction(SIGINT, &old_, nullptr);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SigintGuard() {
    sigaction(SIGINT, &old_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;
  const std::atomic<bool>* flag() const { return &sigint_flag(); }

 private:
  static void on_sigint(int) {
    sigint_flag().store(true);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  struct sigaction old_ {};
  struct sigaction old_term_ {};
};

}  // namespace saunter::cli
