#pragma once
/// Independent seeds derived from one run seed, so that every random stream of a training run
/// (each actor's environment, noise and network initialisation) is reproducible from the seed alone.
#include <cstdint>
#include <random>

#include "saunter/util/seed_mix.hpp"

namespace saunter::learn {

using saunter::derive_seed;
using saunter::mix_seed;

/// The generator every random draw in lib/learn takes explicitly; no global RNG.
using Rng = std::mt19937_64;

}  // namespace saunter::learn
