#pragma once
// A file's whole content as bytes (empty if it cannot be read): for files saunter wrote itself.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace saunter::app::detail {

inline std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace saunter::app::detail
