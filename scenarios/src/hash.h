#pragma once
// Counter-based random draws: a draw depends only on its key (seed, stream, agent, draw), never on
// the order in which draws are made, so crowd placement and the preferred-velocity noise are the
// same for any thread count or evaluation order.
#include <cstdint>

namespace pdm::scenarios::detail {

/// SplitMix64 finaliser.
inline std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Uniform in [0, 1) from the top 53 bits of the hash of the key.
inline double uniform01(std::uint64_t seed, std::uint64_t stream, std::uint64_t agent,
                        std::uint64_t draw) {
  const std::uint64_t h = mix(mix(mix(mix(seed) ^ stream) ^ agent) ^ draw);
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

}  // namespace pdm::scenarios::detail
