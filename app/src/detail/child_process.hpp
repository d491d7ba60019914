#pragma once
// A child process without a shell (paths may hold anything): finding an executable and one run of it.
#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace saunter::app::detail {

/// The executable `name`: a name holding '/' is taken as a path; any other is looked up in the
/// folders of $PATH (an empty entry is the working folder), or, when PATH is unset, in the system's
/// default path confstr(_CS_PATH), as execvp does. nullopt if no regular file there can be executed.
std::optional<std::filesystem::path> find_executable(const std::string& name);

struct ProcessOutcome {
  int exit_code = -1;   ///< -1: did not exit normally (killed by a signal) or could not be started
  std::string errors;   ///< everything it wrote on stderr
  bool stopped = false; ///< `stop` was set while it ran: it was killed (exit_code -1)
};

/// Where a child's stdin and stdout go: an empty path is /dev/null; `stdout_to` is created or truncated.
struct ProcessStreams {
  std::filesystem::path stdin_from, stdout_to;
};

/// Runs `exe args...` with working directory `dir` (empty: this process's), the streams of `io`,
/// stderr captured; waits for it. `stop` (null: never) is looked at every 0.1 s while it runs: once
/// set, the child is killed (SIGTERM, SIGKILL a second later) and reaped, and the outcome is
/// `stopped`. On Linux the child is also killed when the thread that started it dies (PR_SET_PDEATHSIG),
/// so that a process killed while it waits leaves no child behind.
ProcessOutcome run_process(const std::filesystem::path& exe, const std::vector<std::string>& args,
                           const std::filesystem::path& dir, const ProcessStreams& io = {},
                           const std::atomic<bool>* stop = nullptr);

}  // namespace saunter::app::detail
