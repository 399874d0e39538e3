// End-to-end checks of the paper's controller in scenes: a head-on encounter,
// the door scene (the shipped preset and the paper's verbatim), and the
// steady-state spacing in open space.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;
using nlohmann::json;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

json fly(const LoadedScene& s) {
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  while (sim.step_index() < sim.total_steps()) sim.step();
  sim.finish();
  return json::parse(sim.metrics_json(0.0));
}

int64_t collisions(const json& m) {
  int64_t n = 0;
  for (const auto& [rule, c] : m["collisions"].items()) n += c["events"].get<int64_t>();
  return n;
}
}  // namespace

TEST(GrfScenes, TwoRobotsHeadOnPassWithoutViolation) {
  // Two robots of different groups fly straight at each other at the same altitude.
  const std::string text = R"(name: head_on
time: {dt: 0.05, duration: 60.0}
arena: {min: [0, -3, 0], max: [14, 3, 4]}
groups:
  - {name: east, count: 1, start: [2, 0, 2], jitter: 0, goal: [12, 0, 2],
     reference: {type: waypoints, speed: 0.25, points: [[2, 0, 2], [12, 0, 2]]}, controller: grf_heuristic}
  - {name: west, count: 1, start: [12, 0, 2], jitter: 0, goal: [2, 0, 2],
     reference: {type: waypoints, speed: 0.25, points: [[12, 0, 2], [2, 0, 2]]}, controller: grf_heuristic}
)";
  const json m = fly(load_scene_text(text, "head_on.yaml", kScenes, {}, gibbsflock::testing::registry()));
  EXPECT_EQ(collisions(m), 0) << m["collisions"].dump();
  ASSERT_TRUE(m["overall"]["r_dynamic_min"].is_number());  // they did meet
  EXPECT_GT(m["overall"]["r_dynamic_min"].get<double>(), 0.24);
  EXPECT_LT(m["overall"]["r_dynamic_min"].get<double>(), 0.5);
  EXPECT_TRUE(m["success"].get<bool>()) << m["groups"].dump();
}

TEST(GrfScenes, DoorsWithoutCollisionAndAtTheGoals) {
  for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    SceneOptions o;
    o.seed = seed;
    const json m = fly(load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry()));
    EXPECT_EQ(collisions(m), 0) << "seed " << seed << ": " << m["collisions"].dump();
    EXPECT_TRUE(m["success"].get<bool>()) << "seed " << seed << ": " << m["groups"].dump();
    EXPECT_GT(m["controller_stats"]["iterations_per_robot_step"].get<double>(), 1.0);  // inference ran
  }
}

// The paper's controller verbatim (grf_paper: the paper's table, no safety
// filter) on the door scene: its metrics pinned within tolerances around what
// this tree measures (seeds 1-3: r_dev 0.281-0.298 m, L_avg 15.64-15.79 m,
// u_avg 0.232-0.237 m/s^2), and safe with a margin.
TEST(GrfScenes, PaperControllerOnDoorsWithinTolerances) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    SceneOptions o;
    o.seed = seed;
    o.controller = "grf_paper";
    const json m = fly(load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry()));
    const json& all = m["overall"];
    EXPECT_EQ(collisions(m), 0) << "seed " << seed << ": " << m["collisions"].dump();
    EXPECT_TRUE(m["success"].get<bool>()) << "seed " << seed << ": " << m["groups"].dump();
    EXPECT_NEAR(all["r_dev"].get<double>(), 0.29, 0.02) << "seed " << seed;
    EXPECT_NEAR(all["L_avg"].get<double>(), 15.7, 0.3) << "seed " << seed;
    EXPECT_NEAR(all["u_avg"].get<double>(), 0.235, 0.015) << "seed " << seed;
    EXPECT_GT(all["r_inter_min"].get<double>(), 0.30) << "seed " << seed;    // 2 r_c = 0.24
    EXPECT_GT(all["r_static_min"].get<double>(), 0.18) << "seed " << seed;   // r_c = 0.12
    EXPECT_GT(all["r_dynamic_min"].get<double>(), 0.27) << "seed " << seed;  // 2 r_c = 0.24
    EXPECT_NEAR(m["controller_stats"]["candidates_per_robot_step"].get<double>(), 47, 3) << "seed " << seed;
  }
}

TEST(GrfScenes, DoorsNoisyWithoutViolationOverTenSeeds) {
  // Issue 8's acceptance: mild noise, one step of delay, 5 % loss (docs/sensing.md).
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SceneOptions o;
    o.seed = seed;
    const json m = fly(load_scene(kScenes + "/doors_noisy.yaml", o, gibbsflock::testing::registry()));
    EXPECT_EQ(collisions(m), 0) << "seed " << seed << ": " << m["collisions"].dump();
    EXPECT_TRUE(m["success"].get<bool>()) << "seed " << seed << ": " << m["groups"].dump();
    EXPECT_NEAR(m["sensing"]["loss_rate"].get<double>(), 0.05, 0.01);  // the setting reached the run
    EXPECT_GT(m["sensing"]["mean_age"].get<double>(), 0.05 - 1e-9);
  }
}

TEST(GrfScenes, OpenSpaceSpacingWithinFivePercentOfRf) {
  const json m = fly(load_scene(kScenes + "/open_space.yaml", {}, gibbsflock::testing::registry()));
  const double nn = m["groups"]["flock"]["steady_nn_distance"].get<double>();
  EXPECT_NEAR(nn, 0.421, 0.05 * 0.421);
  EXPECT_GT(m["groups"]["flock"]["steady_samples"].get<int64_t>(), 1000);
  EXPECT_EQ(collisions(m), 0);
}
