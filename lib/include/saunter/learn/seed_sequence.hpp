#pragma once
/// Independent seeds derived from one run seed, so that every random stream of a training run
/// (each actor's environment, noise and network initialisation) is reproducible from the seed alone.
#include <cstdint>
#include <random>

namespace saunter::learn {

/// splitmix64 finaliser: a bijection of 64-bit integers that scatters nearby inputs.
std::uint64_t mix_seed(std::uint64_t x);

/// The seed of stream `stream` (e.g. actor 3, or "learner") of a run with seed `run_seed`.
std::uint64_t derive_seed(std::uint64_t run_seed, std::uint64_t stream);

/// The generator every random draw in lib/learn takes explicitly; no global RNG.
using Rng = std::mt19937_64;

}  // namespace saunter::learn
