#pragma once
/// The checkpoint of a long job whose output is `out`, in the scheme of the bifurcation command:
/// finished work is appended as CSV rows to `out.partial` (and to side files `out.partial.<name>`),
/// flushed once per unit of work, with `out.partial.meta.json` whose "parameters" must equal the
/// resuming run's. Every line (the header too) ends with a checksum field seeded by the run's
/// parameters and the stream, so a damaged line or a stream of another run is refused on loading;
/// a torn last line (a crash mid-write, no newline) is dropped.
#include <filesystem>
#include <fstream>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "saunter/model/fall_reason.hpp"

namespace saunter {

/// One CSV file of a checkpoint: `out.partial` (empty suffix) or `out.partial.<suffix>`.
struct PartialStream {
  std::string suffix;
  std::vector<std::string> header;
};

/// Rows are vectors of already formatted fields (without commas, quotes or newlines).
using PartialRows = std::vector<std::vector<std::string>>;

class PartialResults {
 public:
  static std::filesystem::path path(const std::filesystem::path& out, const std::string& suffix = "");
  static std::filesystem::path meta_path(const std::filesystem::path& out);
  /// Whether the meta file or any of the streams exists.
  static bool exists(const std::filesystem::path& out, const std::vector<PartialStream>& streams);
  static void remove(const std::filesystem::path& out, const std::vector<PartialStream>& streams);
  /// The complete rows of each stream (in order), after checking the meta file's "parameters"
  /// against `parameters`. Throws std::invalid_argument with a one-line message if there is no
  /// checkpoint, a file cannot be read or has another header, the parameters differ (naming the
  /// first differing key), or a complete line fails its checksum (naming the file and line).
  static std::vector<PartialRows> load(const std::filesystem::path& out, const std::vector<PartialStream>& streams,
                                       const nlohmann::json& parameters);

  /// Starts a checkpoint: writes `meta` (it must hold "parameters") and every stream with its
  /// header and `initial` rows (atomically), then keeps the streams open for appending. Throws
  /// std::invalid_argument if a file cannot be created; a new checkpoint (no meta.json before) whose
  /// files cannot all be written is removed again, so that no half checkpoint blocks a rerun.
  PartialResults(const std::filesystem::path& out, std::vector<PartialStream> streams, const nlohmann::json& meta,
                 const std::vector<PartialRows>& initial = {});
  ~PartialResults();
  PartialResults(const PartialResults&) = delete;
  PartialResults& operator=(const PartialResults&) = delete;

  /// Appends rows to stream `i` and flushes; thread-safe. Throws std::runtime_error on a write failure.
  void append(std::size_t i, const PartialRows& rows);
  void close();

 private:
  std::filesystem::path out_;
  std::vector<PartialStream> streams_;
  std::vector<std::unique_ptr<std::ofstream>> files_;
  std::vector<std::uint64_t> seeds_;  // checksum seed per stream
  std::mutex mu_;
};

/// Throws std::invalid_argument naming the first key where `theirs` (the parameters recorded in
/// the checkpoint `file`) differs from this run's `parameters`, and `start_over` (what to delete).
void require_same_parameters(const std::filesystem::path& file, const nlohmann::json& theirs,
                             const nlohmann::json& parameters, const std::string& start_over);

/// Fields of one CSV line written by PartialResults (no quoting).
std::vector<std::string> split_partial_line(const std::string& line);
/// The shortest form that round-trips exactly (format_exact); NaN as an empty field.
std::string format_partial_double(double v);
/// Parses a field written by format_partial_double (empty: NaN); throws std::invalid_argument naming `file`.
double parse_partial_double(const std::string& s, const std::filesystem::path& file);
/// Parses an integer field; throws std::invalid_argument naming `file`.
long parse_partial_long(const std::string& s, const std::filesystem::path& file);
/// Parses a fall reason field (to_string(FallReason)); throws std::invalid_argument naming `file`.
FallReason parse_partial_fall_reason(const std::string& s, const std::filesystem::path& file);

}  // namespace saunter
