#pragma once
// The outputs recorded in tests/golden/ (README.md there) and how a run's files are compared with
// them: the golden CLI test and the app-layer test share this.
#include <filesystem>
#include <string>
#include <vector>

namespace saunter::test {

struct GoldenCase {
  std::string name, args;  ///< args with $SRC for the source tree
};

/// The cases of tests/golden/cases.txt.
std::vector<GoldenCase> golden_cases();
/// The case named `name` (throws if there is none).
GoldenCase golden_case(const std::string& name);
/// tests/golden/<name>.
std::filesystem::path golden_dir(const std::string& name);
/// `p` (a file written by a run in `run_dir`) as it is compared: JSON re-printed with the paths of
/// the executable, the run directory and the source tree and the wall-clock figures normalised;
/// CSV with its wall-clock columns zeroed; anything else as it is.
std::string normalised_output(const std::filesystem::path& p, const std::filesystem::path& run_dir);
/// Regular files under `dir`, relative to it, sorted (training checkpoints left out).
std::vector<std::filesystem::path> output_files(const std::filesystem::path& dir);

}  // namespace saunter::test
