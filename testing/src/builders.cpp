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
  return Agent{.id = id, .state = RobotState{p, v}, .u_prev = u_prev, .obstacles = obstacles};
}

BetaPoint static_point(const Vec3& p, int32_t source) {
  return BetaPoint{.p = p, .source = source};
}

BetaPoint sphere(const Vec3& center, double radius, const Vec3& v, int32_t source) {
  return BetaPoint{.p = center, .v = v, .radius = radius, .dynamic = true, .source = source};
}

Observation observation(std::span<const Agent> clique, const Reference& ref, double t) {
  return Observation{.t = t, .limits = paper_limits(), .clique = clique, .reference = &ref};
}

size_t Clique::add(const Vec3& p, const Vec3& v, const Vec3& u_prev, std::vector<BetaPoint> obst) {
  agents.push_back(agent(first_id + static_cast<int>(agents.size()), p, v, {}, u_prev));
  obstacles.push_back(std::move(obst));
  return agents.size() - 1;
}

Observation Clique::observation() {
  for (size_t k = 0; k < agents.size(); ++k)
    agents[k].obstacles = std::span<const BetaPoint>(obstacles[k].data(), obstacles[k].size());
  return Observation{.t = t, .dt = dt, .step = step, .limits = limits,
                     .clique = std::span<const Agent>(agents.data(), agents.size()), .reference = &reference,
                     .snapshot = snapshot};
}

std::vector<RobotState> Clique::neighbour_states() const {
  std::vector<RobotState> out;
  for (size_t k = 1; k < agents.size(); ++k) out.push_back(agents[k].state);
  return out;
}

}  // namespace gibbsflock::testing
