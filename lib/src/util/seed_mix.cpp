#include "saunter/util/seed_mix.hpp"

namespace saunter {

std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t derive_seed(std::uint64_t run_seed, std::uint64_t stream) {
  // Two rounds so that (seed, stream) and (seed + 1, stream - 1) do not collide.
  return mix_seed(mix_seed(run_seed) ^ (stream * 0xd1b54a32d192ed03ULL + 1));
}

}  // namespace saunter
