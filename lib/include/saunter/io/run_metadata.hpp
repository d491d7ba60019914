#pragma once
/// meta.json beside every CSV: what is needed to regenerate the file.
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace saunter {

class WalkerModel;
class Controller;
struct IntegratorOptions;

/// The toolkit version (CMake project version).
const char* saunter_version();
/// The build that computes: compiler and version, build type, -march, extra flags (sanitizers).
const char* saunter_build();
/// The SIMD target the ensemble runs on and those this CPU runs ("avx512 (this CPU runs avx512,
/// avx2, sse2, scalar)", SimdTarget); throws OptionError("SAUNTER_SIMD", ...) for a bad SAUNTER_SIMD.
std::string saunter_simd();

/// What determines a run's numbers: {"model", "controller", "integrator"} (also the parameters a
/// resumed run must match).
nlohmann::json run_identity(const WalkerModel& model, const Controller& controller, const IntegratorOptions& integrator);

/// The common part of every meta.json: command line, version, model with parameters, controller,
/// integrator settings and seed (null when the run draws no random numbers).
nlohmann::json make_run_metadata(const std::string& command_line, const WalkerModel& model,
                                 const Controller& controller, const IntegratorOptions& integrator,
                                 std::optional<unsigned long long> seed);

/// `dir/name.meta.json` for `dir/name.csv`.
std::filesystem::path meta_path_for(const std::filesystem::path& csv);

/// Writes `meta` (plus the CSV's file name and `kind`, what the file holds, e.g. "orbit_diagram")
/// atomically beside `csv`. `saunter plot` recognises a CSV by its kind (docs/plotting.md).
void write_metadata_beside(const std::filesystem::path& csv, nlohmann::json meta, const std::string& kind);

}  // namespace saunter
