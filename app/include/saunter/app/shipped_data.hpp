#pragma once
/// The data shipped with saunter (data/ of the source tree: models/*.toml, policies/, studies/,
/// initial_states.csv), found at run time, never through a path compiled in: installed under the
/// prefix's share/saunter (CMAKE_INSTALL_DATADIR), and in the build tree as <build>/share/saunter,
/// a link to the source data/ that CMake makes.
#include <filesystem>
#include <string>

namespace saunter::app {

/// The shipped-data folder, canonical: $SAUNTER_DATA_DIR if it is set (and nothing else), otherwise
/// the first share/saunter beside or above the binary that holds this code (the `saunter`
/// executable, a test program, or the Python extension): <prefix>/bin/saunter and
/// <prefix>/lib/python3.X/site-packages/saunter/_saunter.so both find <prefix>/share/saunter.
/// A folder counts if it has models/ and policies/. Throws std::invalid_argument (bad input of the
/// environment: exit 2 in the CLI, ValueError in Python), one line naming every folder it looked in.
std::filesystem::path shipped_data_dir();

/// shipped_data_dir() / `relative` (e.g. "policies/arc-foot-ddpg-per.json"); the file need not exist.
std::filesystem::path shipped_data_path(const std::filesystem::path& relative);

}  // namespace saunter::app
