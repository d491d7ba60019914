#pragma once
// What the fuzz targets share: the input as a file (most parsers of user input read files), and a
// way past the checksums of the binary checkpoints, so that mutations reach the parsers behind them.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace saunter::fuzz {

/// A file in a per-process temporary folder holding `bytes`; each call overwrites the same file.
std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, std::size_t size);

/// The bytes of a checkpoint written by util/binary_codec with every checksum recomputed (the file
/// header's and each section's, over as much of the payload as is there), so a mutated payload is
/// parsed instead of being refused at its checksum. Bytes that do not frame a section are kept.
std::string reseal_checkpoint(std::string bytes);

/// Whether SAUNTER_FUZZ_VERBOSE is set: refusals are then printed (to see how deep a seed gets).
bool verbose();

/// Calls `f`, swallowing the one exception type a refusal may throw (std::invalid_argument and its
/// kin: the parsers' documented refusal). Anything else escapes and the fuzzer reports it.
template <class F>
void expect_refusal_or_success(F&& f) {
  try {
    f();
    if (verbose()) std::fprintf(stderr, "fuzz: accepted\n");
  } catch (const std::invalid_argument& e) {
    if (verbose()) std::fprintf(stderr, "fuzz: refused: %s\n", e.what());
  }
}

}  // namespace saunter::fuzz
