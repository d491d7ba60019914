#pragma once
/// A section of the binary codec (util/binary_codec.hpp) as one string of bytes: the form in which
/// the items of a distributed loop travel between processes, checked on arrival like a checkpoint.
#include <sstream>
#include <string>
#include <string_view>

#include "saunter/util/binary_codec.hpp"

namespace saunter {

/// The section (its header, checksum and payload) as bytes.
inline std::string section_bytes(const SectionWriter& w) {
  std::ostringstream os(std::ios::binary);
  w.write_to(os);
  return std::move(os).str();
}

/// Reads a section tagged `tag` from bytes made by section_bytes; throws std::invalid_argument as
/// SectionReader does.
inline SectionReader read_section_bytes(const std::string& bytes, std::string_view tag) {
  std::istringstream is(bytes, std::ios::binary);
  return SectionReader(is, tag);
}

}  // namespace saunter
