// The paper's Theorem 2 as a property: in open space, with a constant
// reference velocity, the heuristic law u_g^0 (apf_heuristic) drives every
// robot's velocity to v_r.
#include <gtest/gtest.h>

#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

TEST(Theorem2, VelocitiesConvergeToReference) {
  const std::string scenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";
  for (uint64_t seed : {1u, 2u, 3u}) {
    SceneOptions o;
    o.controller = "apf_heuristic";
    o.seed = seed;
    // Theorem 2 is continuous-time. With the paper's k_a = 12 (stiffness
    // pi^2 k_a / r_f^2 ~ 670 s^-2) and k_av = 40, one explicit step of 0.05 s
    // overshoots (dt * 2 k_av = 4 > 2), so the sampled law chatters at u_max.
    // The property is checked with gains whose time constants dt resolves.
    for (const char* set : {"groups.*.controller.energies.inter_robot.k_a=1",
                            "groups.*.controller.energies.inter_robot.k_av=2",
                            "groups.*.controller.energies.goal_position.k_rp=0.5",
                            "groups.*.controller.energies.goal_position.k_rv_prime=1"})
      o.overrides.push_back(parse_override(set));
    const LoadedScene s = load_scene(scenes + "/open_space.yaml", o, gibbsflock::testing::registry());
    Simulation sim(s, gibbsflock::testing::registry(), 1);
    const Vec3 v_r(0.25, 0, 0);  // the reference: 36 m at 0.25 m/s along x
    double early = 0.0, late = 0.0;
    while (sim.step_index() < sim.total_steps()) {
      sim.step();
      double worst = 0.0;
      for (const auto& x : sim.states()) worst = std::max(worst, (x.v - v_r).norm());
      if (sim.step_index() == 100) early = worst;  // t = 5 s
      late = worst;
    }
    EXPECT_GT(early, 0.05) << "the flock starts at rest, so it must accelerate";
    EXPECT_LT(late, 1e-6) << "seed " << seed << ": velocities did not converge to v_r";
  }
}

TEST(Theorem2, PaperGainsChatterUnderExplicitSampling) {
  // The measured reason for the gains above: with the paper's gains applied
  // directly as a control law, the velocity error does not settle.
  const std::string scenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";
  SceneOptions o;
  o.controller = "apf_heuristic";
  const LoadedScene s = load_scene(scenes + "/open_space.yaml", o, gibbsflock::testing::registry());
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  double late = 0.0;
  while (sim.step_index() < sim.total_steps()) {
    sim.step();
    if (sim.step_index() > sim.total_steps() - 100)
      for (const auto& x : sim.states()) late = std::max(late, (x.v - Vec3(0.25, 0, 0)).norm());
  }
  EXPECT_GT(late, 1e-3);
}
