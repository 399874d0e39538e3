// The perception of one robot from a snapshot of every robot's state. Shared by
// the simulator and by a robot's own node (node.hpp, framework/dds), so that
// both build bit-identical observations from the same states. It knows robots,
// distances and the World interface only.
#pragma once
#include <span>
#include <vector>

#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/types.hpp"
#include "gibbsflock/worker_pool.hpp"

namespace gibbsflock {

class SceneRuntime;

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
  beta.push_back(BetaPoint{.p = in.states[uj].p, .v = in.states[uj].v, .radius = in.limits.radius, .dynamic = true,
                           .source = -1, .age = in.age.empty() ? 0.0 : in.age[uj]});
  return Perceived::kBeta;
}

// Robot i's observation: the one place it is assembled (the simulator and a robot's node both call it).
inline Observation make_observation(double t, double dt, int64_t step, const Limits& limits,
                                    std::span<const Agent> clique, const Reference* reference, uint64_t snapshot) {
  return Observation{.t = t, .dt = dt, .step = step, .limits = limits, .clique = clique, .reference = reference,
                     .snapshot = snapshot};
}

// The canonical order of beta-points: static first, by source, then by position
// (then velocity and radius), so that a list does not depend on discovery order.
void sort_beta_points(std::vector<BetaPoint>& beta);

// The simulator's perception stage: every robot's true perception at one
// instant, through a uniform grid (cell >= the largest perception radius), with
// buffers reserved once. Robots outside the arena fall in the border cells.
class PerceptionStage {
 public:
  // keep_others: also list each robot's other-group robots within reach (a sensing model needs them).
  PerceptionStage(const SceneRuntime& scene, bool keep_others);
  void perceive(double t, std::span<const RobotState> states, RobotLoop& loop);
  const Perception& truth() const { return truth_; }

 private:
  int cell_index(const Vec3& p) const;
  void sort_into_cells(std::span<const RobotState> states);
  void perceive_one(const PerceptionInput& in, int i);
  static constexpr size_t kReservedNeighbours = 64;    // neighbour buffers reserved per robot (more grow them)
  static constexpr size_t kReservedShapePoints = 256;  // obstacle points reserved per robot (more grow them)

  const SceneRuntime& scene_;
  bool keep_others_ = false;
  Perception truth_;
  double cell_ = 1.0;
  Vec3 origin_ = Vec3::Zero();
  Eigen::Vector3i cells_ = Eigen::Vector3i::Ones();
  std::vector<int> cell_start_, cell_cursor_, cell_items_, robot_cell_;
};

}  // namespace gibbsflock
