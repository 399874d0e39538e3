// The safety filter's check done by hand, for its tests: the least distance
// beyond the safety distance along robot 0's path with u held for `steps`
// plant steps of `dt`, against constant-velocity predictions of every clique
// neighbour (2 r_c) and every perceived obstacle (r_c + r_beta), each heard
// state's distance widened by widen(age, tau). No threat is left out.
#pragma once
#include <algorithm>
#include <limits>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/plant.hpp"

namespace gibbsflock::testing {

template <class Widen>
double held_path_clearance(const Observation& obs, const Vec3& u, Widen widen, int steps = 10, double dt = 0.05) {
  const Limits lim = obs.limits;
  RobotState x = obs.clique[0].state;
  double c = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= steps; ++k) {
    x = Plant(lim.u_max, lim.v_max).step(x, u, dt).next;
    const double tau = k * dt;
    for (size_t j = 1; j < obs.clique.size(); ++j) {
      const Agent& o = obs.clique[j];
      c = std::min(c, (x.p - o.state.p - tau * o.state.v).norm() - 2 * lim.radius - widen(o.age, tau));
    }
    for (const BetaPoint& b : obs.clique[0].obstacles)
      c = std::min(c, (x.p - b.p - tau * b.v).norm() - lim.radius - b.radius - widen(b.age, tau));
  }
  return c;
}

}  // namespace gibbsflock::testing
