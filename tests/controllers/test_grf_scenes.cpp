// End-to-end checks of the paper's controller in scenes: a head-on encounter,
// the door scene (the shipped preset and the paper's verbatim), the steady-state
// spacing in open space, the real experiment's meeting (tello) and a 36-robot
// flock through the doors under the success rule.
#include <gtest/gtest.h>

#include <cmath>

#include "gibbsflock/run.hpp"
#include "gibbsflock/scene_runtime.hpp"
#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

RunMetrics fly(const LoadedScene& s) {
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  while (sim.step_index() < sim.total_steps()) sim.step();
  sim.finish();
  return sim.metrics().result(sim, 0.0);
}

int64_t collisions(const RunMetrics& m) {
  int64_t n = 0;
  for (const RuleResult& r : m.collisions) n += r.events;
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
  const RunMetrics m = fly(load_scene_text(text, "head_on.yaml", kScenes, {}, gibbsflock::testing::registry()));
  EXPECT_EQ(collisions(m), 0) << to_json(m);
  ASSERT_TRUE(std::isfinite(m.overall.r_dynamic_min));  // they did meet
  EXPECT_GT(m.overall.r_dynamic_min, 0.24);
  EXPECT_LT(m.overall.r_dynamic_min, 0.5);
  EXPECT_TRUE(m.success) << to_json(m);
}

TEST(GrfScenes, DoorsWithoutCollisionAndAtTheGoals) {
  for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    SceneOptions o;
    o.seed = seed;
    const RunMetrics m = fly(load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry()));
    EXPECT_EQ(collisions(m), 0) << "seed " << seed << ": " << to_json(m);
    EXPECT_TRUE(m.success) << "seed " << seed << ": " << to_json(m);
    EXPECT_GT(m.controller_stats.iterations_per_robot_step, 1.0);  // inference ran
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
    const RunMetrics m = fly(load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry()));
    const OverallResult& all = m.overall;
    EXPECT_EQ(collisions(m), 0) << "seed " << seed << ": " << to_json(m);
    EXPECT_TRUE(m.success) << "seed " << seed << ": " << to_json(m);
    EXPECT_NEAR(all.r_dev, 0.29, 0.02) << "seed " << seed;
    EXPECT_NEAR(all.L_avg, 15.7, 0.3) << "seed " << seed;
    EXPECT_NEAR(all.u_avg, 0.235, 0.015) << "seed " << seed;
    EXPECT_GT(all.r_inter_min, 0.30) << "seed " << seed;    // 2 r_c = 0.24
    EXPECT_GT(all.r_static_min, 0.18) << "seed " << seed;   // r_c = 0.12
    EXPECT_GT(all.r_dynamic_min, 0.27) << "seed " << seed;  // 2 r_c = 0.24
    EXPECT_NEAR(m.controller_stats.candidates_per_robot_step, 47, 3) << "seed " << seed;
  }
}

TEST(GrfScenes, DoorsNoisyWithoutViolationOverTenSeeds) {
  // The sensing acceptance: mild noise, one step of delay, 5 % loss (docs/sensing.md).
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SceneOptions o;
    o.seed = seed;
    const RunMetrics m = fly(load_scene(kScenes + "/doors_noisy.yaml", o, gibbsflock::testing::registry()));
    EXPECT_EQ(collisions(m), 0) << "seed " << seed << ": " << to_json(m);
    EXPECT_TRUE(m.success) << "seed " << seed << ": " << to_json(m);
    ASSERT_TRUE(m.sensing);
    const SensingStats& st = m.sensing->stats;
    // The setting reached the run: the loss rate and the mean age.
    EXPECT_NEAR(static_cast<double>(st.lost) / static_cast<double>(st.heard + st.lost), 0.05, 0.01);
    EXPECT_GT(st.sum_age / static_cast<double>(st.heard + st.held), 0.05 - 1e-9);
  }
}

// Delay-robust by default: 2 cm / 2 cm/s noise, 100 ms delay, 10 % loss on the
// doors and on the four-way crossing (32 robots). Heard states are extrapolated
// by their age and the filter widens its distance by it (docs/sensing.md,
// "Delay"): no violation, success, and on doors r_dev near the exact run's
// 0.29 m (as heard, without extrapolation, it is 0.56 m). scripts/delay_table.py
// has seeds 1-10.
TEST(GrfScenes, DelayedLossyNoisySensingStaysSafeOnDoorsAndTheCrossing) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    SceneOptions o;
    o.seed = seed;
    for (const char* s : {"sensing.position_noise=0.02", "sensing.velocity_noise=0.02", "sensing.delay=0.1",
                          "sensing.packet_loss=0.1"})
      o.overrides.push_back(parse_override(s));
    const RunMetrics doors = fly(load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry()));
    SceneOptions c;
    c.seed = seed;
    const RunMetrics crossing = fly(load_scene(kScenes + "/crossing_noisy.yaml", c, gibbsflock::testing::registry()));
    for (const RunMetrics* m : {&doors, &crossing}) {
      const std::string at = std::string(m == &doors ? "doors" : "crossing_noisy") + " seed " + std::to_string(seed);
      EXPECT_EQ(collisions(*m), 0) << at << ": " << to_json(*m);
      EXPECT_TRUE(m->success) << at << ": " << to_json(*m);
      ASSERT_TRUE(m->sensing) << at;
      const SensingStats& st = m->sensing->stats;
      EXPECT_NEAR(static_cast<double>(st.lost) / static_cast<double>(st.heard + st.lost), 0.10, 0.01) << at;
      EXPECT_TRUE(m->sensing->options.extrapolate) << at;
    }
    EXPECT_LT(doors.overall.r_dev, 0.34) << "seed " << seed;
    EXPECT_LT(crossing.overall.r_dev, 0.42) << "seed " << seed;
  }
}

TEST(GrfScenes, OpenSpaceSpacingWithinFivePercentOfRf) {
  const RunMetrics m = fly(load_scene(kScenes + "/open_space.yaml", {}, gibbsflock::testing::registry()));
  ASSERT_NE(m.group("flock"), nullptr);
  ASSERT_TRUE(m.group("flock")->steady_nn_distance);
  EXPECT_NEAR(*m.group("flock")->steady_nn_distance, 0.421, 0.05 * 0.421);
  EXPECT_GT(m.group("flock")->steady_samples, 1000);
  EXPECT_EQ(collisions(m), 0);
}

// The paper's real experiment (Sec. IV-B): the Tello pairs avoid each other behind the wall at
// t = 26-32 s. The groups' closest approach must fall in that window, with the other group in
// sensing range (centre distance <= r_s + r_c = 0.8736 m: it is a dynamic beta-point), and the run
// must stay free of collisions and succeed (seeds 1-5, about 0.2 s each).
TEST(GrfScenes, TelloGroupsMeetBehindTheWallAtTwentySixToThirtyTwoSeconds) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    SceneOptions o;
    o.seed = seed;
    const LoadedScene scene = load_scene(kScenes + "/tello.yaml", o, gibbsflock::testing::registry());
    RunOptions ro;
    ro.keep_trajectory = true;
    const RunResult r = run_scene(scene, gibbsflock::testing::registry(), ro);
    const Trajectory& tr = r.trajectory;
    const std::vector<RobotResult>& robots = r.metrics.robots;
    ASSERT_EQ(static_cast<size_t>(tr.robots), robots.size());
    double closest = kNever, when = -1.0;
    for (size_t k = 0; k < tr.t.size(); ++k) {
      const RobotState* x = &tr.states[k * robots.size()];
      for (size_t i = 0; i < robots.size(); ++i)
        for (size_t j = i + 1; j < robots.size(); ++j)
          if (robots[i].group != robots[j].group && (x[i].p - x[j].p).norm() < closest) {
            closest = (x[i].p - x[j].p).norm();
            when = tr.t[k];
          }
    }
    EXPECT_GE(when, 26.0) << "seed " << seed;
    EXPECT_LE(when, 32.0) << "seed " << seed;
    EXPECT_LE(closest, 0.7736 + 0.1) << "seed " << seed;
    EXPECT_NEAR(r.metrics.overall.r_dynamic_min, closest, 1e-12) << "seed " << seed;  // seen as beta-points
    EXPECT_EQ(r.metrics.collision_events, 0) << "seed " << seed;
    EXPECT_TRUE(r.success) << "seed " << seed << ": " << r.metrics_json;
  }
}

// A 36-robot flock through the door scene's purple openings (goal 1 m in from the arena's end wall so the
// 6 x 6 flock fits). It ends with its centroid on the goal and its robots about 1.05 m out, within
// R_g + lattice_margin = 2.5 sqrt(2) 0.421 + 0.3 = 1.79 m but not within robot_tolerance's 0.75 m: the
// rule scales with the flock, and the old rule would have failed the run.
TEST(GrfScenes, ThirtySixRobotsThroughTheDoorsMeetTheScaledSuccessRule) {
  const std::string text = R"(name: doors_36
time: {dt: 0.05, duration: 90.0}
robot: {radius: 0.12, v_max: 0.3, u_max: 0.4, sensing_radius: 0.4631}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
obstacles:
  - type: door_walls
    walls:
      - {x: 5, openings: [{tag: purple, y: -1.5, z: 1.2}, {tag: orange, y: 1.5, z: 1.2}]}
      - {x: 11, openings: [{tag: purple, y: 1.5, z: 1.2}, {tag: orange, y: -1.5, z: 1.2}]}
  - type: cylinders
    cylinders: [{center: [8, 1.2], radius: 0.15}, {center: [8, -1.2], radius: 0.15}]
groups:
  - name: flock
    count: 36
    start: [1.5, -1.5, 1.2]
    spacing: 0.421
    goal: [14, 1.5, 1.2]
    reference:
      type: waypoints
      speed: 0.25
      points: [[1.5, -1.5, 1.2], [4, -1.5, 1.2], [6, -1.5, 1.2], [10, 1.5, 1.2], [12, 1.5, 1.2], [14, 1.5, 1.2]]
    controller: grf_heuristic
)";
  const RunMetrics m = fly(load_scene_text(text, "doors_36.yaml", kScenes, {}, gibbsflock::testing::registry()));
  ASSERT_NE(m.group("flock"), nullptr);
  const GroupResult& g = *m.group("flock");
  EXPECT_EQ(collisions(m), 0) << to_json(m);
  EXPECT_NEAR(g.goal_tolerance, lattice_radius(36, 0.421) + 0.3, 1e-12);
  EXPECT_LE(g.final_centroid_goal_distance, 0.3);
  EXPECT_GT(g.final_max_robot_goal_distance, 0.75);  // the old rule fails
  EXPECT_LE(g.final_max_robot_goal_distance, g.goal_tolerance);
  EXPECT_TRUE(g.at_goal) << to_json(m);
  EXPECT_TRUE(m.success);
}
