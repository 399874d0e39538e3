// The plant, perception and a run's result folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gibbsflock/plant.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

namespace fs = std::filesystem;
using namespace gibbsflock;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";
LoadedScene load(const std::string& text, SceneOptions o = {}) {
  return load_scene_text(text, "scene.yaml", kScenes, o, gibbsflock::testing::registry());
}
}  // namespace

TEST(Plant, SaturatesAccelerationThenVelocity) {
  RobotState x;
  x.p = Vec3(1, 2, 3);
  x.v = Vec3(0.29, 0, 0);
  const PlantStep s = Plant(0.4, 0.3).step(x, Vec3(1.0, 0, 0), 0.05);
  EXPECT_NEAR(s.u_saturated.x(), 0.4, 1e-15);            // |u| <= u_max first
  EXPECT_NEAR(s.next.v.x(), 0.3, 1e-15);                  // then |v+| = 0.29 + 0.02 -> 0.3
  EXPECT_NEAR(s.u_applied.x(), (0.3 - 0.29) / 0.05, 1e-12);  // what the plant really did
  EXPECT_NEAR(s.next.p.x(), 1 + 0.05 * 0.29 + 0.5 * 0.05 * 0.05 * 0.2, 1e-15);
}

TEST(Plant, ScalesVectorsInsteadOfClippingAxes) {
  RobotState x;
  x.v = Vec3(0.2, 0.2, 0.0);  // |v| = 0.283
  const PlantStep s = Plant(0.4, 0.3).step(x, Vec3(0.4, 0.4, 0.0), 0.05);
  EXPECT_NEAR(s.u_saturated.norm(), 0.4, 1e-12);
  EXPECT_NEAR(s.u_saturated.x(), s.u_saturated.y(), 1e-15);  // direction kept
  EXPECT_NEAR(s.next.v.norm(), 0.3, 1e-12);
  EXPECT_NEAR(s.next.v.x(), s.next.v.y(), 1e-15);
}

TEST(Plant, ExactDoubleIntegratorWithoutSaturation) {
  RobotState x;
  x.p = Vec3(0.1, 0.2, 0.3);
  x.v = Vec3(0.05, -0.02, 0.01);
  const Vec3 u(0.1, 0.05, -0.02);
  const PlantStep s = Plant(0.4, 0.3).step(x, u, 0.05);
  EXPECT_TRUE(s.next.p.isApprox(x.p + 0.05 * x.v + 0.5 * 0.0025 * u, 1e-14));
  EXPECT_TRUE(s.next.v.isApprox(x.v + 0.05 * u, 1e-14));
}

TEST(Perception, SetsFollowTheRules) {
  // a0 (4.8,0,1) and a1 (5.2,0,1) are neighbours (0.4 <= r_s = 0.4631).
  // b0 at (5.2,0.5,1) is another group: seen by a1 at 0.5 <= r_s + r_c = 0.5831, not by a0 (0.640).
  // The box surface at y = -0.45 is 0.45 from a1 (seen, <= r_s) and 0.541 from a0 (not seen).
  // The moving sphere (radius 0.1) at (4.4,0,1) is 0.4 from a0 (<= r_s + 0.1) and 0.8 from a1.
  const LoadedScene s = load(R"(name: perception
arena: {min: [0, -3, 0], max: [16, 3, 3]}
obstacles:
  - {type: boxes, boxes: [{center: [5.2, -0.55, 1], size: [0.2, 0.2, 0.2]}]}
  - {type: moving_spheres, spheres: [{radius: 0.1, speed: 0.0001, waypoints: [[4.4, 0, 1], [4.4, 0, 2]]}]}
groups:
  - {name: a, count: 2, start: [5, 0, 1], spacing: 0.4, jitter: 0, goal: [5, 0, 1],
     reference: {type: waypoints, speed: 0.1, points: [[5, 0, 1]]}, controller: apf_heuristic}
  - {name: b, count: 1, start: [5.2, 0.5, 1], jitter: 0, goal: [5.2, 0.5, 1],
     reference: {type: waypoints, speed: 0.1, points: [[5.2, 0.5, 1]]}, controller: apf_heuristic}
)");
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  ASSERT_EQ(sim.robot_count(), 3);
  EXPECT_TRUE(sim.states()[0].p.isApprox(Vec3(4.8, 0, 1)));
  EXPECT_TRUE(sim.states()[1].p.isApprox(Vec3(5.2, 0, 1)));
  sim.sense();
  EXPECT_EQ(sim.neighbours(0), std::vector<int>{1});
  EXPECT_EQ(sim.neighbours(1), std::vector<int>{0});
  EXPECT_TRUE(sim.neighbours(2).empty());  // groups do not see each other as neighbours
  // a0: only the moving sphere.
  ASSERT_EQ(sim.perceived(0).size(), 1u);
  EXPECT_TRUE(sim.perceived(0)[0].dynamic);
  EXPECT_NEAR(sim.perceived(0)[0].radius, 0.1, 1e-12);
  // a1: the box's closest point (static first) and robot b0 (dynamic, radius r_c).
  ASSERT_EQ(sim.perceived(1).size(), 2u);
  EXPECT_FALSE(sim.perceived(1)[0].dynamic);
  EXPECT_TRUE(sim.perceived(1)[0].p.isApprox(Vec3(5.2, -0.45, 1), 1e-12));
  EXPECT_TRUE(sim.perceived(1)[1].dynamic);
  EXPECT_TRUE(sim.perceived(1)[1].p.isApprox(Vec3(5.2, 0.5, 1), 1e-12));
  EXPECT_NEAR(sim.perceived(1)[1].radius, 0.12, 1e-12);
  // b0 sees a1 (0.5) as a dynamic obstacle but not a0 (0.640).
  ASSERT_EQ(sim.perceived(2).size(), 1u);
  EXPECT_TRUE(sim.perceived(2)[0].p.isApprox(Vec3(5.2, 0, 1), 1e-12));
}

TEST(Perception, StartChecks) {
  const std::string base = R"(name: start
arena: {min: [0, -3, 0], max: [16, 3, 3]}
obstacles:
  - {type: boxes, boxes: [{center: [5, 0, 1], size: [1, 1, 1]}]}
groups:
  - {name: a, count: 1, start: START, jitter: 0, goal: [2, 0, 1],
     reference: {type: waypoints, speed: 0.1, points: [[2, 0, 1]]}, controller: apf_heuristic}
)";
  auto with = [&](const std::string& start) {
    std::string t = base;
    t.replace(t.find("START"), 5, start);
    return t;
  };
  try {
    Simulation sim(load(with("[5, 0, 1]")), gibbsflock::testing::registry(), 1);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("inside or touching an obstacle"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Simulation(load(with("[2, 0, 1]")), gibbsflock::testing::registry(), 1));
}

TEST(Run, WritesResultFolderAndIsDeterministic) {
  SceneOptions o;
  o.controller = "apf_heuristic";
  o.overrides = {parse_override("time.duration=6")};
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry());
  const std::string a = gibbsflock::testing::temp_dir("run_a"), b = gibbsflock::testing::temp_dir("run_b"), c = gibbsflock::testing::temp_dir("run_c");
  RunOptions opts;
  opts.out_dir = a;
  run_scene(s, gibbsflock::testing::registry(), opts);
  opts.out_dir = b;
  run_scene(s, gibbsflock::testing::registry(), opts);
  opts.out_dir = c;
  opts.threads = 2;  // doors has 8 robots, below the parallel threshold: see ThreadsDoNotChangeAByte
  run_scene(s, gibbsflock::testing::registry(), opts);
  for (const char* f : {"config.yaml", "trajectory.csv", "metrics.json", "scene.json", "reference_purple.csv",
                        "reference_orange.csv", "status.json"})
    EXPECT_TRUE(fs::exists(fs::path(a) / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(a) / "trajectory.csv.partial"));
  const std::string ta = gibbsflock::testing::read_file(a + "/trajectory.csv");
  EXPECT_EQ(ta, gibbsflock::testing::read_file(b + "/trajectory.csv"));
  EXPECT_EQ(ta, gibbsflock::testing::read_file(c + "/trajectory.csv"));  // threads do not change a byte
  // 120 steps + the final state, 8 robots, one header line.
  EXPECT_EQ(std::count(ta.begin(), ta.end(), '\n'), 1 + 121 * 8);
  const std::string m = gibbsflock::testing::read_file(a + "/metrics.json");
  for (const char* key : {"\"r_dev\"", "\"u_avg\"", "\"u_avg_applied\"", "\"L_avg\"", "\"r_static_min\"",
                          "\"r_dynamic_min\"", "\"steady_nn_distance\"", "\"collisions\"", "\"t_cal_avg\"", "\"success\""})
    EXPECT_NE(m.find(key), std::string::npos) << key;
}

TEST(Run, ThreadsDoNotChangeAByte) {
  // 16 robots (doors_n8), above the parallel threshold, so the worker pool runs.
  SceneOptions o;
  o.overrides = {parse_override("time.duration=8")};
  const LoadedScene s = load_scene(kScenes + "/doors_n8.yaml", o, gibbsflock::testing::registry());
  ASSERT_GE(16, Simulation::parallel_threshold());
  std::string first;
  for (int threads : {1, 2, 3}) {
    RunOptions opts;
    opts.out_dir = gibbsflock::testing::temp_dir("threads");
    opts.threads = threads;
    run_scene(s, gibbsflock::testing::registry(), opts);
    const std::string t = gibbsflock::testing::read_file(opts.out_dir + "/trajectory.csv");
    if (first.empty()) first = t;
    EXPECT_EQ(t, first) << threads << " threads";
  }
}

TEST(Run, EffectiveConfigReproducesTheRun) {
  // config.yaml, run again, gives the same scene geometry and the same trajectory.
  SceneOptions o;
  o.overrides = {parse_override("time.duration=3")};
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry());
  RunOptions a;
  a.out_dir = gibbsflock::testing::temp_dir("cfg_a");
  run_scene(s, gibbsflock::testing::registry(), a);
  const LoadedScene again = load_scene(a.out_dir + "/config.yaml", {}, gibbsflock::testing::registry());
  RunOptions b;
  b.out_dir = gibbsflock::testing::temp_dir("cfg_b");
  run_scene(again, gibbsflock::testing::registry(), b);
  EXPECT_EQ(gibbsflock::testing::read_file(a.out_dir + "/scene.json"), gibbsflock::testing::read_file(b.out_dir + "/scene.json"));
  EXPECT_EQ(gibbsflock::testing::read_file(a.out_dir + "/trajectory.csv"), gibbsflock::testing::read_file(b.out_dir + "/trajectory.csv"));
}

TEST(Run, RefusesExistingFolderWithoutForce) {
  SceneOptions o;
  o.controller = "apf_heuristic";
  o.overrides = {parse_override("time.duration=0.5")};
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry());
  RunOptions opts;
  opts.out_dir = gibbsflock::testing::temp_dir("exists");
  std::ofstream(opts.out_dir + "/metrics.json") << "{}";
  EXPECT_THROW(run_scene(s, gibbsflock::testing::registry(), opts), OutputError);
  opts.force = true;
  EXPECT_NO_THROW(run_scene(s, gibbsflock::testing::registry(), opts));
}

TEST(Run, FaultStopsTheRunNamingPluginRobotAndStep) {
  for (const std::string mode : {"nan", "throw"}) {
    const std::string text = std::string(R"(name: fault
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - {name: a, count: 2, start: [2, 0, 1], goal: [3, 0, 1],
     reference: {type: waypoints, speed: 0.1, points: [[2, 0, 1]]},
     controller: {type: faulty_controller, library: )") +
                             GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR + "/libgibbsflock_nan_controller.so, mode: " + mode +
                             ", from_step: 4}}\n";
    Registry reg;
    reg.load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
    const LoadedScene s = load_scene_text(text, "/tmp/fault.yaml", "/tmp", {}, reg);
    RunOptions opts;
    opts.out_dir = gibbsflock::testing::temp_dir("fault");
    try {
      run_scene(s, reg, opts);
      FAIL() << "no error";
    } catch (const RunError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("controller 'faulty_controller'"), std::string::npos) << m;
      EXPECT_NE(m.find("robot 0"), std::string::npos) << m;
      EXPECT_NE(m.find("step 4"), std::string::npos) << m;
      if (mode == "throw") EXPECT_NE(m.find("deliberate failure"), std::string::npos) << m;
      else EXPECT_NE(m.find("non-finite"), std::string::npos) << m;
    }
    EXPECT_FALSE(fs::exists(opts.out_dir + "/metrics.json"));
    EXPECT_FALSE(fs::exists(opts.out_dir + "/trajectory.csv"));
    EXPECT_TRUE(fs::exists(opts.out_dir + "/FAILED"));
    EXPECT_NE(gibbsflock::testing::read_file(opts.out_dir + "/status.json").find("failed"), std::string::npos);
  }
}

TEST(Run, SamplerWritingPastItsBufferStopsTheRun) {
  // The sampler returns a legal count, so only the guard column can tell.
  const std::string text = std::string(R"(name: overrun
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - {name: a, count: 3, start: [2, 0, 1], goal: [3, 0, 1],
     reference: {type: waypoints, speed: 0.1, points: [[2, 0, 1]]},
     controller: {type: grf_predictive,
       sampler: {type: overrun_sampler, library: )") +
                           GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR + R"(/libgibbsflock_overrun_sampler.so, capacity: 5, extra: 1},
       energies: [{type: inter_robot}, {type: goal_position}]}}
)";
  Registry reg;
  reg.load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
  const LoadedScene s = load_scene_text(text, "/tmp/overrun.yaml", "/tmp", {}, reg);
  RunOptions opts;
  opts.out_dir = gibbsflock::testing::temp_dir("overrun");
  try {
    run_scene(s, reg, opts);
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("sampler 'overrun_sampler' wrote past its candidate buffer"), std::string::npos) << m;
    EXPECT_NE(m.find("robot 0"), std::string::npos) << m;
    EXPECT_NE(m.find("step 0"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(opts.out_dir + "/metrics.json"));
  EXPECT_TRUE(fs::exists(opts.out_dir + "/FAILED"));
}

TEST(Run, SamplerWithinItsBufferRuns) {
  // The same plugin with extra: 0 is well behaved: the guard does not fire.
  const std::string text = std::string(R"(name: in_bounds
arena: {min: [0, -3, 0], max: [16, 3, 3]}
time: {duration: 1}
groups:
  - {name: a, count: 3, start: [2, 0, 1], goal: [3, 0, 1],
     reference: {type: waypoints, speed: 0.1, points: [[2, 0, 1]]},
     controller: {type: grf_predictive,
       sampler: {type: overrun_sampler, library: )") +
                           GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR + R"(/libgibbsflock_overrun_sampler.so, capacity: 5, extra: 0},
       energies: [{type: inter_robot}, {type: goal_position}]}}
)";
  Registry reg;
  reg.load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
  const LoadedScene s = load_scene_text(text, "/tmp/in_bounds.yaml", "/tmp", {}, reg);
  RunOptions opts;
  opts.out_dir = gibbsflock::testing::temp_dir("in_bounds");
  EXPECT_NO_THROW(run_scene(s, reg, opts));
  EXPECT_TRUE(fs::exists(opts.out_dir + "/metrics.json"));
}

TEST(Run, ControlTimeBudgetWarnsOrFails) {
  auto scene = [](const std::string& action) {
    return std::string(R"(name: budget
arena: {min: [0, -3, 0], max: [16, 3, 3]}
time: {duration: 0.5, control_budget: 0.002, over_budget: )") + action + R"(}
groups:
  - {name: a, count: 2, start: [2, 0, 1], goal: [3, 0, 1],
     reference: {type: waypoints, speed: 0.1, points: [[2, 0, 1]]},
     controller: {type: faulty_controller, library: )" +
           GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR + "/libgibbsflock_nan_controller.so, mode: slow, sleep_ms: 10, from_step: 2}}\n";
  };
  Registry reg;
  reg.load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
  {
    // A 10 ms sleep cannot fit a 2 ms budget, however fast the machine.
    const LoadedScene s = load_scene_text(scene("fail"), "/tmp/budget.yaml", "/tmp", {}, reg);
    RunOptions opts;
    opts.out_dir = gibbsflock::testing::temp_dir("budget_fail");
    try {
      run_scene(s, reg, opts);
      FAIL() << "no error";
    } catch (const RunError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("controller 'faulty_controller' took"), std::string::npos) << m;
      EXPECT_NE(m.find("over time.control_budget"), std::string::npos) << m;
      EXPECT_NE(m.find("robot 0"), std::string::npos) << m;
      EXPECT_NE(m.find("step 2"), std::string::npos) << m;
    }
    EXPECT_TRUE(fs::exists(opts.out_dir + "/FAILED"));
  }
  {
    const LoadedScene s = load_scene_text(scene("warn"), "/tmp/budget.yaml", "/tmp", {}, reg);
    RunOptions opts;
    opts.out_dir = gibbsflock::testing::temp_dir("budget_warn");
    const RunResult r = run_scene(s, reg, opts);
    // Steps 2..9 of both robots are over budget: 8 steps x 2 robots.
    EXPECT_NE(r.metrics_json.find("\"over_budget_robot_steps\": 16"), std::string::npos) << r.metrics_json;
  }
}

TEST(Run, NestedEnergyFaultNamesTheEnergy) {
  // An energy inside grf_predictive that throws, or returns NaN (which would
  // otherwise pass through the mean field as a quietly wrong choice).
  for (const std::string mode : {"nan", "throw"}) {
    const std::string text = std::string(R"(name: energy_fault
arena: {min: [0, -3, 0], max: [16, 3, 3]}
time: {duration: 10}
groups:
  - {name: a, count: 2, start: [2, 0, 1], goal: [6, 0, 1],
     reference: {type: waypoints, speed: 0.2, points: [[2, 0, 1], [6, 0, 1]]},
     controller: {type: grf_predictive, sampler: {type: heuristic_cone},
       energies: [{type: inter_robot}, {type: goal_position},
                  {type: faulty_energy, name: bad_term, library: )") +
                             GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR + "/libgibbsflock_faulty_energy.so, mode: " + mode +
                             ", x_from: 2.4}]}}\n";
    Registry reg;
    reg.load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
    const LoadedScene s = load_scene_text(text, "/tmp/energy_fault.yaml", "/tmp", {}, reg);
    RunOptions opts;
    opts.out_dir = gibbsflock::testing::temp_dir("energy_fault_" + mode);
    try {
      run_scene(s, reg, opts);
      FAIL() << "no error (" << mode << ")";
    } catch (const RunError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("controller 'grf_predictive'"), std::string::npos) << m;
      EXPECT_NE(m.find("energy 'bad_term' (type faulty_energy)"), std::string::npos) << m;
      EXPECT_NE(m.find(mode == "nan" ? "non-finite unary energy" : "deliberate energy failure"), std::string::npos) << m;
      EXPECT_NE(m.find("step "), std::string::npos) << m;
    }
    EXPECT_FALSE(fs::exists(opts.out_dir + "/metrics.json"));
    EXPECT_TRUE(fs::exists(opts.out_dir + "/FAILED"));
  }
}
