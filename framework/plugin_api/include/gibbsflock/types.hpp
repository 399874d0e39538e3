// Plain data exchanged between the host and its plugins. No behaviour lives here.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace gibbsflock {

using Vec3 = Eigen::Vector3d;

struct RobotState {
  Vec3 p = Vec3::Zero();  // position [m]
  Vec3 v = Vec3::Zero();  // velocity [m/s]
};

// A beta-robot (Olfati-Saber's virtual agent): the closest surface point of a
// static shape (radius 0, velocity 0) or the centre of a dynamic obstacle.
struct BetaPoint {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  double radius = 0.0;   // r_beta: 0 for static points
  bool dynamic = false;  // other-group robot or moving obstacle
  int32_t source = -1;   // index of the obstacle source (or -1 for a robot of another group)
  double age = 0.0;      // seconds since this state was measured (0 with exact sensing)
};

struct ReferenceSample {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
};

// Physical limits shared by every robot of a scene.
struct Limits {
  double radius = 0.12;          // r_c [m]
  double v_max = 0.3;            // [m/s]
  double u_max = 0.4;            // [m/s^2]
  double sensing_radius = 0.4631;  // r_s [m]
};

class Reference;

// One robot as robot i knows it: its state, its last applied control and the
// obstacles perceived around it (the simulator answers obstacle queries at a
// member's position, which a real robot would get from a shared map).
struct Agent {
  int32_t id = -1;
  RobotState state;
  Vec3 u_prev = Vec3::Zero();
  std::span<const BetaPoint> obstacles;
  double age = 0.0;  // seconds since `state` was measured (0 for the robot itself and with exact sensing)
};

// Everything a controller may use to compute robot i's control at time t.
struct Observation {
  double t = 0.0;
  double dt = 0.05;
  int64_t step = 0;
  Limits limits;
  // clique[0] is the robot itself, the rest its same-group neighbours within r_s.
  std::span<const Agent> clique;
  const Reference* reference = nullptr;  // the group's reference, queried at any time
  // Non-zero when perception is exact and this call belongs to one synchronous
  // step: then every observer of the step gets the same Agent data for the same
  // robot id, and equal snapshots mean the same world. Controllers may share
  // work between the robots of a group under it. 0: share nothing (imperfect
  // sensing, one robot on its own, a hand-made observation).
  uint64_t snapshot = 0;
};

// Counters a controller reports for one control step (for metrics and benchmarks).
struct ControlReport {
  int64_t candidates = 0;        // candidate controls evaluated (all clique members)
  int64_t iterations = 0;        // mean-field sweeps
  int64_t energy_evaluations = 0;  // unary entries + pairwise matrix entries of the clique model
  int64_t reused_evaluations = 0;  // of those, taken from work another robot of the group did this step
};

}  // namespace gibbsflock
