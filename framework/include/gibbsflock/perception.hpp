// The perception of one robot from a snapshot of every robot's state. Shared by
// the simulator and by a robot's own node (node.hpp, framework/dds), so that
// both build bit-identical observations from the same states. It knows robots,
// distances and the World interface only.
#pragma once
#include <span>
#include <vector>

#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/types.hpp"

namespace gibbsflock {

struct PerceptionInput {
  const World* world = nullptr;
  Limits limits;
  std::span<const RobotState> states;  // every robot, by index
  std::span<const int> group;          // group index per robot; negative: an obstacle to every robot
  std::span<const BetaPoint> moving;   // moving obstacles at the time of the snapshot
  std::span<const double> age;         // age of each robot's state [s]; empty: all 0
};

// Robot i's perception, in three calls so that a caller chooses which robots
// it tests (a grid's neighbourhood, or every robot it heard: any superset of
// the robots in reach, in any order, gives the same result):
//   begin:    clears the lists and adds one closest point per static shape within r_s;
//   consider: robot j (j != i) becomes a neighbour (same group, within r_s) or a
//             dynamic beta-point (other group, within r_s + r_c);
//   end:      adds the moving obstacles within r_s + radius, sorts the neighbours
//             by index and the beta-points canonically.
enum class Perceived { kNone, kNeighbour, kBeta };
void perception_begin(const PerceptionInput& in, int i, std::vector<int>& neighbours, std::vector<BetaPoint>& beta);
void perception_end(const PerceptionInput& in, int i, std::vector<int>& neighbours, std::vector<BetaPoint>& beta);

inline Perceived perception_consider(const PerceptionInput& in, int i, int j, std::vector<int>& neighbours,
                                     std::vector<BetaPoint>& beta) {
  const size_t ui = static_cast<size_t>(i), uj = static_cast<size_t>(j);
  const double d = (in.states[uj].p - in.states[ui].p).norm();
  if (in.group[uj] >= 0 && in.group[uj] == in.group[ui]) {
    if (d > in.limits.sensing_radius) return Perceived::kNone;
    neighbours.push_back(j);
    return Perceived::kNeighbour;
  }
  if (d > in.limits.sensing_radius + in.limits.radius) return Perceived::kNone;
  BetaPoint b;
  b.p = in.states[uj].p;
  b.v = in.states[uj].v;
  b.radius = in.limits.radius;
  b.dynamic = true;
  b.source = -1;
  if (!in.age.empty()) b.age = in.age[uj];
  beta.push_back(b);
  return Perceived::kBeta;
}

// The canonical order of beta-points: static first, by source, then by position
// (then velocity and radius), so that a list does not depend on discovery order.
void sort_beta_points(std::vector<BetaPoint>& beta);

}  // namespace gibbsflock
