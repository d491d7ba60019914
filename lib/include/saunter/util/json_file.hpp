#pragma once
/// A JSON file a user gives (a policy, a linear feedback): read and parsed with every failure as
/// one std::invalid_argument that names the file, so that a directory, an unreadable file, broken
/// JSON or a number JSON cannot hold (1e999) is bad input, never an internal error.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace saunter {

/// `where` names the file in messages ("policy file p.json").
nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& where);

/// nlohmann's message without its "[json.exception.type_error.302] " id (which is for its
/// developers, not for our users).
inline std::string json_error_text(const nlohmann::json::exception& e) {
  const std::string what = e.what();
  const auto b = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && b != std::string::npos ? what.substr(b + 2) : what;
}

/// Runs `read` (which takes fields out of a parsed document) and turns nlohmann's exceptions (a
/// string where a number belongs, an array where an object belongs, a missing key read with at())
/// into std::invalid_argument "<where>: <what>".
template <class F>
auto with_json_fields(const std::string& where, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(where + ": a field has the wrong type or is missing (" + json_error_text(e) + ")");
  }
}

}  // namespace saunter
