#include "saunter/io/initial_states.hpp"

namespace saunter {
namespace {
NamedInitialState make(const char* name, double t1, double w1, double w2, double slope) {
  StateVector s(3);
  s << t1, w1, w2;
  return {name, s, slope};
}
}  // namespace

const std::vector<NamedInitialState>& table3_states() {
  static const std::vector<NamedInitialState> states{make("a", 0.37149, -1.24226, 2.97253, 0.078),
                                                     make("b", 0.24678, -1.20521, 0.15476, 0.121)};
  return states;
}

std::optional<NamedInitialState> find_table3_state(const std::string& name) {
  for (const auto& s : table3_states())
    if (s.name == name) return s;
  return std::nullopt;
}

}  // namespace saunter
