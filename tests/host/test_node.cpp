// A robot's node (RobotNode) computes, from the true states, exactly the
// in-process command: the transport seam with every robot's node in this
// process (support/nodes_in_process.hpp) gives a byte-identical trajectory,
// and so does the command source RobotNodeCommands over whole runs.
// With imperfect sensing: tests/sensing/test_noisy.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "gibbsflock/node.hpp"
#include "gibbsflock/simulator.hpp"
#include "gibbsflock/run.hpp"
#include "support/nodes_in_process.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;
namespace fs = std::filesystem;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";
using gibbsflock::testing::NodesInProcess;

void expect_same(const std::string& scene_file, const std::vector<std::string>& sets, const std::string& preset = "") {
  SceneOptions o;
  o.controller = preset;
  for (const auto& s : sets) o.overrides.push_back(parse_override(s));
  const LoadedScene s = load_scene(scene_file, o, gibbsflock::testing::registry());
  RunOptions a;
  a.out_dir = gibbsflock::testing::temp_dir("node_inproc");
  run_scene(s, gibbsflock::testing::registry(), a);
  Simulation probe(s, gibbsflock::testing::registry(), 1);
  NodesInProcess nodes(s, gibbsflock::testing::registry(), probe.robot_count());
  RunOptions b;
  b.out_dir = gibbsflock::testing::temp_dir("node_nodes");
  b.transport = &nodes;
  run_scene(s, gibbsflock::testing::registry(), b);
  const std::string ta = gibbsflock::testing::read_file(a.out_dir + "/trajectory.csv");
  ASSERT_FALSE(ta.empty());
  EXPECT_EQ(ta, gibbsflock::testing::read_file(b.out_dir + "/trajectory.csv")) << scene_file << " " << preset;
  EXPECT_NE(gibbsflock::testing::read_file(b.out_dir + "/metrics.json").find("\"nodes_in_process\""), std::string::npos);
}
}  // namespace

TEST(RobotNode, ParsesGroupSlashIndex) {
  const LoadedScene s = load_scene(kScenes + "/doors.yaml", {}, gibbsflock::testing::registry());
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  EXPECT_EQ(parse_robot("purple/0", sim.groups()), 0);
  EXPECT_EQ(parse_robot("orange/3", sim.groups()), 7);
  for (const char* bad : {"purple/4", "purple/-1", "purple/x", "green/0", "purple", "/1", "purple/"})
    EXPECT_THROW(parse_robot(bad, sim.groups()), ConfigError) << bad;
  try {
    parse_robot("green/0", sim.groups());
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("purple (0-3), orange (0-3)"), std::string::npos) << e.what();
  }
}

TEST(RobotNode, NodesInProcessGiveTheRunByteForByte) {
  expect_same(kScenes + "/doors.yaml", {"time.duration=25"});
  expect_same(kScenes + "/doors.yaml", {"time.duration=25"}, "olfati_saber");
  // Static, other-group and moving beta-points: the pillar field, and doors with a sphere crossing.
  expect_same(kScenes + "/scale.yaml", {"time.duration=4"});
  expect_same(kScenes + "/doors.yaml",
              {"time.duration=30", "obstacles.moving_spheres.spheres=[{radius: 0.15, speed: 0.1, waypoints: [[8, -2.5, 1.2], [8, 2.5, 1.2]]}]"});
}

namespace {
// metrics.json but its wall-clock figures and the share of clique work a robot reused
// from another's (a node shares none): the rest must not depend on the command source.
nlohmann::json deterministic(const std::string& metrics_json) {
  nlohmann::json m = nlohmann::json::parse(metrics_json);
  m.erase("timing");
  for (auto& [name, g] : m["groups"].items()) g.erase("reference_build_seconds");
  m["controller_stats"].erase("reused_evaluation_share");
  return m;
}

struct RunFiles {
  std::string trajectory;
  nlohmann::json metrics;
  double reused_share = 0;
};

RunFiles run_with(const LoadedScene& s, CommandSourceKind commands, int threads, const std::string& tag) {
  RunOptions o;
  o.out_dir = gibbsflock::testing::temp_dir(tag);
  o.force = true;
  o.threads = threads;
  o.commands = commands;
  const RunResult r = run_scene(s, gibbsflock::testing::registry(), o);
  return {gibbsflock::testing::read_file(o.out_dir + "/trajectory.csv"), deterministic(r.metrics_json),
          r.metrics.controller_stats.reused_evaluation_share};
}

LoadedScene scene_of(const std::string& file, const std::vector<std::string>& sets) {
  SceneOptions o;
  for (const auto& s : sets) o.overrides.push_back(parse_override(s));
  return load_scene(kScenes + "/" + file, o, gibbsflock::testing::registry());
}
}  // namespace

// The whole of doors and doors_noisy (its sensing model run by every node for its group) with
// every robot's command from its own node: the in-process run's trajectory.csv and metrics.
TEST(RobotNodeCommands, DoorsAndDoorsNoisyRunsEqualTheInProcessRuns) {
  for (const char* file : {"doors.yaml", "doors_noisy.yaml"}) {
    const LoadedScene s = scene_of(file, {});
    const RunFiles a = run_with(s, CommandSourceKind::kInProcess, 1, "nodes_a");
    const RunFiles b = run_with(s, CommandSourceKind::kNodes, 1, "nodes_b");
    ASSERT_FALSE(a.trajectory.empty());
    EXPECT_EQ(a.trajectory, b.trajectory) << file;
    EXPECT_EQ(a.metrics, b.metrics) << file;
    EXPECT_EQ(b.reused_share, 0.0) << file;  // a node computes its clique alone
  }
  // Exact sensing: in-process, grf_heuristic's robots share clique work (so the share is left out above).
  EXPECT_GT(run_with(scene_of("doors.yaml", {"time.duration=20"}), CommandSourceKind::kInProcess, 1, "nodes_c").reused_share,
            0.0);
}

// 16 robots on 2 threads: the nodes run in parallel (RobotLoop), each with its own scene.
TEST(RobotNodeCommands, ParallelNodesEqualTheSerialInProcessRun) {
  const LoadedScene s = scene_of("doors_noisy.yaml", {"groups.*.count=8", "time.duration=20"});
  const RunFiles a = run_with(s, CommandSourceKind::kInProcess, 1, "nodes_p1");
  const RunFiles b = run_with(s, CommandSourceKind::kNodes, 2, "nodes_p2");
  ASSERT_FALSE(a.trajectory.empty());
  EXPECT_EQ(a.trajectory, b.trajectory);
  EXPECT_EQ(a.metrics, b.metrics);
}

// compute_control asks the command source (no cast to a source type): a robot alone gives the
// same command from its node as from its in-process controller; a transport, or a node with a
// sensing model, cannot give one and says so.
TEST(RobotNodeCommands, ComputeControlComesFromTheCommandSource) {
  const LoadedScene s = scene_of("doors.yaml", {"time.duration=20"});
  Simulation in_process(s, gibbsflock::testing::registry(), 1);
  Simulation nodes(s, gibbsflock::testing::registry(), SimulationOptions{1, nullptr, CommandSourceKind::kNodes});
  EXPECT_EQ(nodes.command_source().name(), "nodes");
  for (int k = 0; k < 300; ++k) {
    in_process.step();
    nodes.step();
  }
  in_process.sense();
  nodes.sense();
  for (int i = 0; i < in_process.robot_count(); ++i) {
    ControlReport ra, rb;
    EXPECT_EQ(in_process.compute_control(i, ra), nodes.compute_control(i, rb)) << "robot " << i;
    EXPECT_EQ(ra.candidates, rb.candidates);
    EXPECT_EQ(rb.reused_evaluations, 0);
  }
  NodesInProcess transport(s, gibbsflock::testing::registry(), in_process.robot_count());
  Simulation remote(s, gibbsflock::testing::registry(), SimulationOptions{1, &transport});
  remote.sense();
  ControlReport r;
  EXPECT_THROW(remote.compute_control(0, r), RunError);
  Simulation noisy(scene_of("doors_noisy.yaml", {}), gibbsflock::testing::registry(),
                   SimulationOptions{1, nullptr, CommandSourceKind::kNodes});
  noisy.sense();
  EXPECT_THROW(noisy.compute_control(0, r), RunError);
  EXPECT_THROW(Simulation(s, gibbsflock::testing::registry(), SimulationOptions{1, &transport, CommandSourceKind::kNodes}),
               std::invalid_argument);
}
