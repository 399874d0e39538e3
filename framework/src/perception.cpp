#include "gibbsflock/perception.hpp"

#include <algorithm>

namespace gibbsflock {

void perception_begin(const PerceptionInput& in, int i, std::vector<int>& neighbours, std::vector<BetaPoint>& beta) {
  neighbours.clear();
  beta.clear();
  in.world->static_points(in.states[static_cast<size_t>(i)].p, in.limits.sensing_radius, beta);
}

void perception_end(const PerceptionInput& in, int i, std::vector<int>& neighbours, std::vector<BetaPoint>& beta) {
  const Vec3& p = in.states[static_cast<size_t>(i)].p;
  for (const BetaPoint& b : in.moving)
    if ((b.p - p).norm() <= in.limits.sensing_radius + b.radius) beta.push_back(b);
  std::sort(neighbours.begin(), neighbours.end());  // canonical order: by robot index
  sort_beta_points(beta);
}

void sort_beta_points(std::vector<BetaPoint>& beta) {
  // std::sort (no buffer, unlike stable_sort); the order is total up to identical points.
  std::sort(beta.begin(), beta.end(), [](const BetaPoint& a, const BetaPoint& b) {
    if (a.dynamic != b.dynamic) return !a.dynamic;
    if (a.source != b.source) return a.source < b.source;
    for (int k = 0; k < 3; ++k)
      if (a.p[k] != b.p[k]) return a.p[k] < b.p[k];
    for (int k = 0; k < 3; ++k)
      if (a.v[k] != b.v[k]) return a.v[k] < b.v[k];
    return a.radius < b.radius;
  });
}

}  // namespace gibbsflock
