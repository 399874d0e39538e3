// splitmix64: the seeded 64-bit mix for deterministic draws (the start lattice,
// SensingNoise, a plugin's own seeds), in one place for host and plugins. Written
// out, not <random>'s distributions, so that a draw is the same with every
// standard library.
#pragma once
#include <cstdint>

namespace gibbsflock {

// The generator's increment: a splitmix64 stream's state advances by it per draw.
inline constexpr uint64_t kSplitMixGamma = 0x9E3779B97F4A7C15ULL;

// The output of a splitmix64 stream at state `x` (its finaliser applied to x + gamma);
// also a good hash of one 64-bit word.
constexpr uint64_t splitmix64(uint64_t x) {
  uint64_t z = x + kSplitMixGamma;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// A double in [0, 1) from the top 53 bits of a draw.
constexpr double unit_double(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace gibbsflock
