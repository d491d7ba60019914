#include "saunter/util/json_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace saunter {

nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& where) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw std::invalid_argument(where + ": is a directory, not a file");
  if (!std::filesystem::exists(file, ec)) throw std::invalid_argument(where + ": does not exist");
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  if (in) text << in.rdbuf();
  if (!in && !in.eof()) throw std::invalid_argument(where + ": cannot be read");
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(where + ": not valid JSON, or a number beyond double (NaN and Infinity are not JSON): " +
                                json_error_text(e));
  }
}

}  // namespace saunter
