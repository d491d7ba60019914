#pragma once
/// Independent seeds derived from one run seed, so that every random stream of a run (each actor of
/// a training run, each walk on rough terrain) is reproducible from the seed alone and independent of
/// how the work is split.
#include <cstdint>

namespace saunter {

/// splitmix64 finaliser: a bijection of 64-bit integers that scatters nearby inputs.
std::uint64_t mix_seed(std::uint64_t x);

/// The seed of stream `stream` (e.g. actor 3, or walk 1041) of a run with seed `run_seed`.
std::uint64_t derive_seed(std::uint64_t run_seed, std::uint64_t stream);

}  // namespace saunter
