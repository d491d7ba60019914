#include "saunter/io/sealed_json.hpp"

#include <fstream>
#include <stdexcept>
#include <string>

#include "saunter/util/binary_codec.hpp"

namespace saunter {

namespace {

// Of the compact dump: keys sorted, numbers in their shortest round-trip form.
std::string checksum_of(const nlohmann::json& object) { return fnv1a64_hex(object.dump()); }

}  // namespace

void seal_json(nlohmann::json& object) {
  object.erase("checksum");
  object["checksum"] = checksum_of(object);
}

nlohmann::json read_sealed_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot be read");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument(file.string() + ": not a JSON object");
  const auto c = j.find("checksum");
  if (c == j.end() || !c->is_string()) throw std::invalid_argument(file.string() + ": has no checksum");
  const std::string stored = c->get<std::string>();
  j.erase("checksum");
  if (stored != checksum_of(j)) throw std::invalid_argument(file.string() + ": is corrupt or was edited (checksum mismatch)");
  return j;
}

}  // namespace saunter
