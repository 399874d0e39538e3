// SensingNoise (the seeded draws a sensing model makes) and the delay check,
// here in the plugin API so that a sensing plugin links no host code.
#include <cmath>
#include <sstream>

#include "gibbsflock/sensing_model.hpp"
#include "gibbsflock/splitmix.hpp"

namespace gibbsflock {

double SensingNoise::uniform(int64_t step, int observer, int target, int component) const {
  uint64_t h = splitmix64(seed_ ^ 0x5E45196ULL);
  h = splitmix64(h ^ static_cast<uint64_t>(step));
  h = splitmix64(h ^ (static_cast<uint64_t>(static_cast<uint32_t>(observer)) << 32 | static_cast<uint32_t>(target)));
  h = splitmix64(h ^ static_cast<uint64_t>(component));
  return unit_double(h);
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

int delay_in_steps(const Params& p, double delay, double dt) {
  const double steps = delay / dt;
  if (std::abs(steps - std::round(steps)) > 1e-6) {
    std::ostringstream msg;
    msg << "delay (" << delay << " s) must be a multiple of time.dt (" << dt << " s): robots hear states once per step";
    p.fail("delay", msg.str());
  }
  if (std::round(steps) > 10000) p.fail("delay", "delay is more than 10000 steps; the history would not fit");
  return static_cast<int>(std::lround(steps));
}

}  // namespace gibbsflock
