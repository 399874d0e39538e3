// A robot's node (RobotNode) computes, from the true states, exactly the
// in-process command: the transport seam with every robot's node in this
// process (support/nodes_in_process.hpp) gives a byte-identical trajectory.
// With imperfect sensing: tests/sensing/test_noisy.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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
