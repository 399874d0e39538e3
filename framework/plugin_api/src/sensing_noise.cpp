// SensingNoise: the seeded draws a sensing model makes, here in the plugin API
// so that a sensing plugin links no host code.
#include <cmath>

#include "gibbsflock/sensing_model.hpp"

namespace gibbsflock {

namespace {
// splitmix64's finaliser: a good 64-bit mix, cheap enough per draw.
uint64_t mix(uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

double SensingNoise::uniform(int64_t step, int observer, int target, int component) const {
  uint64_t h = mix(seed_ ^ 0x5E45196ULL);
  h = mix(h ^ static_cast<uint64_t>(step));
  h = mix(h ^ (static_cast<uint64_t>(static_cast<uint32_t>(observer)) << 32 | static_cast<uint32_t>(target)));
  h = mix(h ^ static_cast<uint64_t>(component));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double SensingNoise::gaussian(int64_t step, int observer, int target, int component) const {
  // Box-Muller on two independent draws; 1 - u keeps the logarithm finite.
  const double u1 = 1.0 - uniform(step, observer, target, 2 * component + 1000);
  const double u2 = uniform(step, observer, target, 2 * component + 1001);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Vec3 SensingNoise::gaussian3(int64_t step, int observer, int target, int component) const {
  return Vec3(gaussian(step, observer, target, component), gaussian(step, observer, target, component + 1),
              gaussian(step, observer, target, component + 2));
}

}  // namespace gibbsflock
