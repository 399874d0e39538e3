// Commands set from outside the process's controllers (SimulationOptions::external_groups,
// Simulation::set_commands) and perceiving a step once before it (Simulation::prepare_step).
#include <gtest/gtest.h>

#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

// Two groups far apart (neither perceives the other), both with the APF controller.
LoadedScene two_groups(const std::string& extra = "") {
  return load_scene_text(extra + R"(name: external
time: {dt: 0.05, duration: 1.0}
arena: {min: [0, -5, 0], max: [16, 5, 3]}
obstacles: []
groups:
  - name: a
    count: 2
    start: [2, -3, 1.2]
    goal: [4, -3, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[2, -3, 1.2], [4, -3, 1.2]]}
    controller: apf_heuristic
  - name: b
    count: 2
    start: [12, 3, 1.2]
    goal: [10, 3, 1.2]
    reference: {type: waypoints, speed: 0.25, points: [[12, 3, 1.2], [10, 3, 1.2]]}
    controller: apf_heuristic
)",
                         "scene.yaml", kScenes, {}, gibbsflock::testing::registry());
}

SimulationOptions external(std::vector<std::string> groups) {
  SimulationOptions o;
  o.external_groups = std::move(groups);
  return o;
}
}  // namespace

TEST(ExternalCommands, TheGroupFollowsTheCommandsSetAndTheOthersTheirControllers) {
  const LoadedScene scene = two_groups();
  Simulation plain(scene, gibbsflock::testing::registry(), 1);
  Simulation sim(scene, gibbsflock::testing::registry(), external({"b"}));
  EXPECT_FALSE(sim.external(0));
  EXPECT_TRUE(sim.external(1));
  const std::vector<Vec3> u = {Vec3(-0.1, 0.0, 0.0), Vec3(0.0, 0.2, -0.05)};
  const std::vector<RobotState> x0 = sim.states();
  sim.set_commands(1, u);
  sim.step();
  plain.step();
  for (int k = 0; k < 2; ++k) {
    const size_t i = static_cast<size_t>(2 + k);
    // The plant from rest, below u_max and v_max: v' = u dt, p' = p + u dt^2 / 2.
    EXPECT_NEAR((sim.states()[i].v - 0.05 * u[static_cast<size_t>(k)]).norm(), 0.0, 1e-15);
    EXPECT_NEAR((sim.states()[i].p - x0[i].p - 0.5 * 0.0025 * u[static_cast<size_t>(k)]).norm(), 0.0, 1e-15);
    EXPECT_EQ(sim.u_cmd()[i], u[static_cast<size_t>(k)]);
    EXPECT_EQ(sim.reports()[i].candidates, 0);  // no controller was asked
  }
  for (size_t i = 0; i < 2; ++i) {  // group a: its own controller, as without external commands
    EXPECT_EQ(sim.states()[i].p, plain.states()[i].p);
    EXPECT_EQ(sim.states()[i].v, plain.states()[i].v);
  }
}

TEST(ExternalCommands, AStepWithoutCommandsFailsNamingTheRobotAndTheStep) {
  Simulation sim(two_groups(), gibbsflock::testing::registry(), external({"b"}));
  sim.set_commands(1, std::vector<Vec3>(2, Vec3::Zero()));
  sim.step();
  try {
    sim.step();  // the commands are for one step
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    EXPECT_EQ(std::string(e.what()),
              "controller 'apf_heuristic' got no command for this step: group b's commands are set from outside "
              "(Simulation::set_commands) (group b, robot 2 (#0 of the group), step 1 (t = 0.05 s))");
  }
  EXPECT_EQ(sim.step_index(), 1);
  const std::vector<Vec3> not_finite = {Vec3(std::nan(""), 0, 0), Vec3::Zero()};
  sim.set_commands(1, not_finite);
  EXPECT_THROW(sim.step(), RunError);
}

TEST(ExternalCommands, RefusesWhatCannotBeMeant) {
  const LoadedScene scene = two_groups();
  EXPECT_THROW(Simulation(scene, gibbsflock::testing::registry(), external({"c"})), std::invalid_argument);
  SimulationOptions nodes = external({"b"});
  nodes.commands = CommandSourceKind::kNodes;
  EXPECT_THROW(Simulation(scene, gibbsflock::testing::registry(), nodes), std::invalid_argument);
  Simulation sim(scene, gibbsflock::testing::registry(), external({"b"}));
  EXPECT_THROW(sim.set_commands(0, std::vector<Vec3>(2, Vec3::Zero())), std::invalid_argument);  // not external
  EXPECT_THROW(sim.set_commands(1, std::vector<Vec3>(3, Vec3::Zero())), std::invalid_argument);  // wrong count
  EXPECT_THROW(sim.set_commands(2, std::vector<Vec3>(2, Vec3::Zero())), std::invalid_argument);  // no group
}

TEST(PrepareStep, ObservingBeforeAStepPerceivesOnceAndChangesNothing) {
  // With a sensing model a second perception would draw new noise and change the run.
  const LoadedScene scene = two_groups("sensing: {position_noise: 0.02, velocity_noise: 0.02}\n");
  Simulation plain(scene, gibbsflock::testing::registry(), 1);
  Simulation watched(scene, gibbsflock::testing::registry(), 1);
  for (int k = 0; k < 10; ++k) {
    watched.prepare_step();
    const Observation obs = watched.observation(1);
    EXPECT_EQ(obs.step, k);
    EXPECT_EQ(obs.clique[0].state.p, watched.states()[1].p);
    watched.prepare_step();  // once per step: a second call perceives nothing again
    watched.step();
    plain.step();
  }
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(watched.states()[i].p, plain.states()[i].p);
    EXPECT_EQ(watched.states()[i].v, plain.states()[i].v);
  }
  // Every state heard once per step: 10 steps of 4 robots hearing their one neighbour.
  EXPECT_EQ(plain.sensing_stats().heard, 40);
  EXPECT_EQ(watched.sensing_stats().heard, plain.sensing_stats().heard);
}
