// Builders for hand-made plugin inputs: the paper's limits and a scene context,
// a straight-line reference, agents, beta-points, observations and cliques
// that own what their observations point into. Part of gibbsflock::testing
// (testing/README.md).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/plugin.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/types.hpp"

namespace gibbsflock::testing {

// The paper's limits: r_c 0.12 m, v_max 0.3 m/s, u_max 0.4 m/s^2, r_s 0.4631 m.
Limits paper_limits();

// The scene context used when a test does not give one: paper_limits(), dt 0.05 s,
// duration 80 s, arena [0,16] x [-3,3] x [0,3], seed 1, scene name "test".
SceneInfo default_scene();

// x_r(t) = [p0 + v t; v], for ever (end_time() is infinity).
class LineReference final : public Reference {
 public:
  LineReference(const Vec3& p0, const Vec3& v) : p0_(p0), v_(v) {}
  void configure(const Params&, const BuildContext&) override {}
  ReferenceSample sample(double t) const override { return {p0_ + t * v_, v_}; }
  double end_time() const override;

 private:
  Vec3 p0_, v_;
};

// A clique member: id, state (p, v), the obstacles it perceives, its last applied control.
Agent agent(int id, const Vec3& p, const Vec3& v, std::span<const BetaPoint> obstacles = {},
            const Vec3& u_prev = Vec3::Zero());
// A static beta-point: a closest surface point (v = 0, radius 0, not dynamic).
BetaPoint static_point(const Vec3& p, int32_t source = -1);
// A dynamic beta-point: a moving sphere (or a robot of another group) of `radius`.
BetaPoint sphere(const Vec3& center, double radius, const Vec3& v, int32_t source = -1);

// An observation of `clique` (robot itself first) at time t: paper_limits(), dt 0.05 s,
// step 0, snapshot 0 (nothing shared). The clique and the reference must outlive it.
Observation observation(std::span<const Agent> clique, const Reference& ref, double t = 0.0);

// A clique that owns its members' obstacle lists and its reference, so that the
// observations it hands out stay valid while it lives (and is not moved).
struct Clique {
  std::vector<Agent> agents;
  std::vector<std::vector<BetaPoint>> obstacles;  // obstacles[k]: what agents[k] perceives
  LineReference reference{Vec3::Zero(), Vec3::Zero()};
  double t = 0.0;
  double dt = 0.05;
  int64_t step = 0;
  uint64_t snapshot = 0;
  Limits limits = paper_limits();
  int first_id = 0;  // agents get ids first_id, first_id + 1, ...

  // Appends a member; returns its index.
  size_t add(const Vec3& p, const Vec3& v, const Vec3& u_prev = Vec3::Zero(), std::vector<BetaPoint> obst = {});
  // Points every member's obstacle span at its list and returns the observation of agents[0].
  Observation observation();
  // The states of agents[1..] (what an energy's HeuristicInput calls neighbours).
  std::vector<RobotState> neighbour_states() const;
};

}  // namespace gibbsflock::testing
