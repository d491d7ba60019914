#pragma once
// gnuplot as a child process (run by detail::run_process): where it is, and what its errors say.
#include <filesystem>
#include <optional>
#include <string>

#include "child_process.hpp"

namespace saunter::app::detail {

/// The gnuplot executable: $SAUNTER_GNUPLOT if set (a path, or a name looked up on PATH), else
/// `gnuplot` on PATH (found as find_executable finds names); nullopt if there is none that can be executed.
std::optional<std::filesystem::path> find_gnuplot();

/// The line of gnuplot's stderr that says what went wrong ("fig.gp" line 12: ..., not a warning),
/// else its first non-empty line that is not a warning, else its first warning.
std::string gnuplot_error_line(const std::string& errors);

}  // namespace saunter::app::detail
