// Key functions of the interfaces live here, in the host library, so that
// every plugin shares one vtable and typeinfo per interface.
#include "gibbsflock/controller.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/sampler.hpp"

namespace gibbsflock {

Plugin::~Plugin() = default;
BuildContext::~BuildContext() = default;
StaticShape::~StaticShape() = default;
World::~World() = default;

std::vector<std::pair<double, ReferenceSample>> Reference::tabulate(double dt, double t_end) const {
  std::vector<std::pair<double, ReferenceSample>> rows;
  const auto n = static_cast<int64_t>(std::floor(t_end / dt + 1e-9));
  rows.reserve(static_cast<size_t>(n) + 1);
  for (int64_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    rows.emplace_back(t, sample(t));
  }
  return rows;
}

}  // namespace gibbsflock
