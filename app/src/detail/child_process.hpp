#pragma once
// A child process without a shell (paths may hold anything): finding an executable and one run of it.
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
};

/// Where a child's stdin and stdout go: an empty path is /dev/null; `stdout_to` is created or truncated.
struct ProcessStreams {
  std::filesystem::path stdin_from, stdout_to;
};

/// Runs `exe args...` with working directory `dir` (empty: this process's), the streams of `io`,
/// stderr captured; waits for it.
ProcessOutcome run_process(const std::filesystem::path& exe, const std::vector<std::string>& args,
                           const std::filesystem::path& dir, const ProcessStreams& io = {});

}  // namespace saunter::app::detail
