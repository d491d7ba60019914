#pragma once
/// The one check of an output path, made before any work starts or any file is written.
#include <filesystem>
#include <optional>
#include <string>

namespace saunter {

/// Why an existing `path` must not be replaced by an output (a device node, a FIFO, a socket, a
/// symbolic link, a directory), or nullopt when it is a regular file or does not exist.
std::optional<std::string> not_replaceable(const std::filesystem::path& path);

/// Throws OptionError(field, path, why) unless `path` can be written as an output file: it is not
/// empty, not a directory, device, FIFO, socket or symbolic link, its folder exists and is writable or can be created (AtomicFile creates
/// it), and an existing file there is writable (a read-only file is refused, as cp does).
void check_output_path(const std::string& field, const std::filesystem::path& path);

/// An output folder (a study's, a learning study's): an existing one must be a directory; a new one
/// must be creatable, by the rules of check_output_path. Throws OptionError on `field`.
void check_output_directory(const std::string& field, const std::filesystem::path& dir);

/// Throws OptionError(field_b, b, "must differ from {field_a}") if the two name the same file.
void check_distinct_outputs(const std::string& field_a, const std::filesystem::path& a, const std::string& field_b,
                            const std::filesystem::path& b);

/// `dir/stem<suffix>` for `dir/stem.ext` (basin.csv -> basin_attractors.csv).
std::filesystem::path sibling_path(const std::filesystem::path& path, const std::string& suffix);

}  // namespace saunter
