#pragma once
// gnuplot as a child process: where it is, and one run of a script in a given folder.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace saunter::app::detail {

/// The gnuplot executable: $SAUNTER_GNUPLOT if set (a path, or a name looked up on PATH), else
/// `gnuplot` on PATH; nullopt if there is none that can be executed.
std::optional<std::filesystem::path> find_gnuplot();

struct ProcessOutcome {
  int exit_code = -1;   ///< -1: did not exit normally (killed by a signal) or could not be started
  std::string errors;   ///< everything it wrote on stderr
};

/// Runs `exe args...` with working directory `dir`, stdin from /dev/null, stdout discarded.
ProcessOutcome run_process(const std::filesystem::path& exe, const std::vector<std::string>& args,
                           const std::filesystem::path& dir);

/// The line of gnuplot's stderr that says what went wrong ("fig.gp" line 12: ..., not a warning),
/// else its first non-empty line that is not a warning, else its first warning.
std::string gnuplot_error_line(const std::string& errors);

}  // namespace saunter::app::detail
