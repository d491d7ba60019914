#include <sstream>
#include <stdexcept>

#include "saunter/learn/trainer.hpp"
#include "saunter/util/option_error.hpp"

// The noise allocations of the seed's Table 2 (and custom lists): one NoiseOptions per unit.
namespace saunter::learn {

std::vector<NoiseOptions> unit_allocation(const std::string& spec, const NoiseOptions& base) {
  auto make = [&](NoiseKind k, int n, std::vector<NoiseOptions>& out) {
    NoiseOptions o = base;
    o.kind = k;
    for (int i = 0; i < n; ++i) out.push_back(o);
  };
  std::vector<NoiseOptions> out;
  if (spec == "ddpg") {
    make(NoiseKind::ou, 1, out);
  } else if (spec == "apex-2") {
    make(NoiseKind::gaussian, 1, out);
    make(NoiseKind::ou, 1, out);
  } else if (spec == "apex-4") {
    make(NoiseKind::gaussian, 2, out);
    make(NoiseKind::ou, 1, out);
    make(NoiseKind::parameter, 1, out);
  } else if (spec == "apex-6") {
    make(NoiseKind::gaussian, 2, out);
    make(NoiseKind::ou, 2, out);
    make(NoiseKind::parameter, 2, out);
  } else {
    std::stringstream ss(spec);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto colon = item.find(':');
      const std::string kind = item.substr(0, colon);
      int n = 1;
      if (colon != std::string::npos) {
        try {
          std::size_t used = 0;
          n = std::stoi(item.substr(colon + 1), &used);
          if (used != item.size() - colon - 1) throw std::invalid_argument("");
        } catch (const std::exception&) {
          n = -1;
        }
      }
      NoiseKind k;
      try {
        k = parse_noise_kind(kind);
      } catch (const std::invalid_argument&) {
        throw OptionError("actors", "'" + spec + "'",
                          "expected ddpg, apex-2, apex-4, apex-6 or a list like gaussian:2,ou:1,parameter:1");
      }
      if (n < 1 || n > 64) throw OptionError("actors", "'" + spec + "'", "counts must be in [1, 64]");
      make(k, n, out);
    }
    if (out.empty() || out.size() > 64) throw OptionError("actors", "'" + spec + "'", "between 1 and 64 units");
  }
  return out;
}

}  // namespace saunter::learn
