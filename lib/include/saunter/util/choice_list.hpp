#pragma once
/// The allowed values of an input as a message lists them: "a", "a or b", "a, b or c".
#include <string>
#include <vector>

namespace saunter {

inline std::string or_list(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? (i + 1 == items.size() ? " or " : ", ") : "") + items[i];
  return s;
}

}  // namespace saunter
