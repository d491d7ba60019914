#pragma once
/// The checkpoint of a running comparison whose output is `out`: `out.partial`, in the binary codec
/// (util/binary_codec.hpp), holding the run's description and every finished slope's rows. Rows
/// carry free text (a controller's reason for not being built at a slope), which the CSV scheme of
/// the other checkpoints cannot hold, and a comparison has few slopes of slow rows, so the file is
/// rewritten whole (atomically) after each slope: it is always one complete, checked state.
#include <filesystem>
#include <mutex>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/analysis/controller_comparison.hpp"

namespace saunter::analysis {

class ComparisonCheckpoint {
 public:
  static std::filesystem::path path(const std::filesystem::path& out);
  static bool exists(const std::filesystem::path& out);
  static void remove(const std::filesystem::path& out);
  /// The finished slopes of the checkpoint of `out`, after checking that it was made with
  /// `parameters` (comparison_parameters) and that its slopes are slopes of `opt`'s grid, each once.
  /// Throws std::invalid_argument with a one-line message naming the file otherwise, or if it is
  /// missing, truncated or corrupt.
  static std::vector<SlopeComparison> load(const std::filesystem::path& out, const ComparisonOptions& opt,
                                           const nlohmann::json& parameters);

  /// The checkpoint of `out` with `meta` (it must hold "parameters") and the slopes already
  /// finished (from load). Nothing is written until a slope finishes or write() is called, so a
  /// run refused at its first slope (a controller spec that does not parse) leaves no file.
  ComparisonCheckpoint(std::filesystem::path out, nlohmann::json meta, std::vector<SlopeComparison> finished);
  /// Adds a finished slope and rewrites the file; thread-safe. Throws IoError if it cannot be written.
  void append(const SlopeComparison& s);
  /// Writes the file as it stands (a run stopped before its first slope finished keeps its
  /// description, so --resume finds it).
  void write();

 private:
  void write_locked() const;

  std::filesystem::path out_;
  nlohmann::json meta_;
  std::vector<SlopeComparison> slopes_;
  std::mutex mu_;
};

}  // namespace saunter::analysis
