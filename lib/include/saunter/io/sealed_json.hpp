#pragma once
/// A JSON record that a later run trusts (a learning study's finished run, reused on resume) carries
/// a "checksum" of the rest of it, so an edited or damaged record is refused instead of being
/// reported as a result.
#include <filesystem>

#include <nlohmann/json.hpp>

namespace saunter {

/// Adds "checksum": FNV-1a 64 (hex) of the object's compact dump without that key.
void seal_json(nlohmann::json& object);

/// The object of a sealed file, without its "checksum". Throws std::invalid_argument naming `file`
/// if it cannot be read, is not JSON, has no checksum or fails it.
nlohmann::json read_sealed_json(const std::filesystem::path& file);

}  // namespace saunter
