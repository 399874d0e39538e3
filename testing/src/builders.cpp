#include "gibbsflock/testing/builders.hpp"

#include <limits>

namespace gibbsflock::testing {

Limits paper_limits() { return Limits{0.12, 0.3, 0.4, 0.4631}; }

SceneInfo default_scene() {
  SceneInfo s;
  s.scene_name = "test";
  s.seed = 1;
  s.dt = 0.05;
  s.duration = 80.0;
  s.limits = paper_limits();
  s.arena_min = Vec3(0, -3, 0);
  s.arena_max = Vec3(16, 3, 3);
  return s;
}

double LineReference::end_time() const { return std::numeric_limits<double>::infinity(); }

Agent agent(int id, const Vec3& p, const Vec3& v, std::span<const BetaPoint> obstacles, const Vec3& u_prev) {
  Agent a;
  a.id = id;
  a.state = RobotState{p, v};
  a.u_prev = u_prev;
  a.obstacles = obstacles;
  return a;
}

BetaPoint static_point(const Vec3& p, int32_t source) {
  BetaPoint b;
  b.p = p;
  b.source = source;
  return b;
}

BetaPoint sphere(const Vec3& center, double radius, const Vec3& v, int32_t source) {
  BetaPoint b;
  b.p = center;
  b.v = v;
  b.radius = radius;
  b.dynamic = true;
  b.source = source;
  return b;
}

Observation observation(std::span<const Agent> clique, const Reference& ref, double t) {
  Observation o;
  o.t = t;
  o.clique = clique;
  o.reference = &ref;
  o.limits = paper_limits();
  return o;
}

size_t Clique::add(const Vec3& p, const Vec3& v, const Vec3& u_prev, std::vector<BetaPoint> obst) {
  agents.push_back(agent(first_id + static_cast<int>(agents.size()), p, v, {}, u_prev));
  obstacles.push_back(std::move(obst));
  return agents.size() - 1;
}

Observation Clique::observation() {
  for (size_t k = 0; k < agents.size(); ++k)
    agents[k].obstacles = std::span<const BetaPoint>(obstacles[k].data(), obstacles[k].size());
  Observation o;
  o.t = t;
  o.dt = dt;
  o.step = step;
  o.limits = limits;
  o.snapshot = snapshot;
  o.clique = std::span<const Agent>(agents.data(), agents.size());
  o.reference = &reference;
  return o;
}

std::vector<RobotState> Clique::neighbour_states() const {
  std::vector<RobotState> out;
  for (size_t k = 1; k < agents.size(); ++k) out.push_back(agents[k].state);
  return out;
}

}  // namespace gibbsflock::testing
