// Lockstep over DDS: every tick waits for every robot's command, so a
// distributed run writes exactly the in-process run's trajectory.
#include <cstdlib>
#include <set>

#include "dds_test.hpp"

using namespace gibbsflock::testing;
using namespace gibbsflock::testing::dds;

namespace {
std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

// The keys the transport block had before it was typed (TransportStats): lockstep, exact sensing, no node lost.
void expect_lockstep_keys(const nlohmann::json& t) {
  EXPECT_EQ(keys(t), (std::set<std::string>{
                         "name", "mode", "domain", "timeout", "timeouts", "robots", "wall_seconds", "wait_per_step",
                         "ticks_published", "states_published", "state_publish_rate_hz", "commands_received",
                         "command_rate_hz", "braked_robot_steps", "command_latency_ms", "lost_nodes",
                         "node_state_rate_hz", "states_received_by_nodes", "states_used", "states_held", "states_lost",
                         "loss_rate", "robots_dropped", "state_age_ticks", "state_age_ms", "events", "per_robot"}));
  EXPECT_EQ(keys(t["command_latency_ms"]), (std::set<std::string>{"mean", "max"}));
  EXPECT_EQ(keys(t["state_age_ms"]), (std::set<std::string>{"mean", "max", "p95_of_oldest_per_command"}));
  EXPECT_TRUE(t["events"].is_array() && t["events"].empty());
  for (const auto& r : t["per_robot"]) {
    EXPECT_EQ(keys(r), (std::set<std::string>{"robot", "commands", "braked_steps", "timeouts", "command_latency_ms",
                                              "lost", "node"}));
    EXPECT_TRUE(r["lost"].is_null());
    EXPECT_EQ(keys(r["node"]), (std::set<std::string>{"states_received", "state_rate_hz", "states_used", "states_held",
                                                       "states_lost", "robots_dropped", "state_age_ticks",
                                                       "state_age_ms"}));
    EXPECT_EQ(keys(r["node"]["state_age_ticks"]), (std::set<std::string>{"mean", "max"}));
  }
}

void expect_identical(const std::string& scene_args, int domain) {
  const std::string a = temp_dir("ls_run"), b = temp_dir("ls_dds");
  std::string out;
  ASSERT_EQ(run_cli("run " + scene_args + " --quiet --force --out " + a, &out), 0) << out;
  ASSERT_EQ(launch(scene_args + " --mode lockstep --out " + b, domain, &out), 0) << out;
  const std::string ta = read(a + "/trajectory.csv");
  ASSERT_GT(ta.size(), 1000u);
  EXPECT_TRUE(ta == read(b + "/trajectory.csv")) << "trajectory.csv differs: " << scene_args;
  EXPECT_EQ(read(a + "/config.yaml"), read(b + "/config.yaml"));
  EXPECT_EQ(read(a + "/scene.json"), read(b + "/scene.json"));
  auto ma = metrics(a), mb = metrics(b);
  // Each node computes its robot alone, so nothing is shared between robots:
  // the same controls from the unshared path (docs/architecture.md).
  EXPECT_EQ(mb["controller_stats"]["reused_evaluation_share"].get<double>(), 0.0);
  ma["controller_stats"].erase("reused_evaluation_share");
  mb["controller_stats"].erase("reused_evaluation_share");
  for (const char* k : {"overall", "collisions", "success", "robots", "controller_stats"})
    if (ma.contains(k)) {
      EXPECT_EQ(ma[k], mb[k]) << k;
    }
  const auto& t = mb["transport"];
  EXPECT_EQ(t["name"], "dds");
  EXPECT_EQ(t["mode"], "lockstep");
  EXPECT_EQ(t["timeouts"], 0);
  EXPECT_EQ(t["lost_nodes"], 0);
  EXPECT_EQ(t["braked_robot_steps"], 0);
  EXPECT_EQ(t["state_age_ticks"]["max"], 0.0);
  EXPECT_GT(t["command_rate_hz"].get<double>(), 0.0);
  EXPECT_GT(t["node_state_rate_hz"].get<double>(), 0.0);
  EXPECT_EQ(t["per_robot"].size(), 8u);
  expect_lockstep_keys(t);
}
}  // namespace

TEST(Lockstep, ShortDoorsIsByteIdenticalToRun) {
  expect_identical(kDoors + " --seed 1 --set time.duration=10", 101);
}

TEST(Lockstep, FullDoorsIsByteIdenticalToRun) {
  // The acceptance run: the whole 80 s door scene (about 5 s of wall time on loopback).
  expect_identical(kDoors + " --seed 1", 102);
}

TEST(Lockstep, BaselineAndSeedAreByteIdenticalToo) {
  expect_identical(kDoors + " --seed 3 --controller olfati_saber --set time.duration=15", 103);
}

TEST(Lockstep, SimAndNodesStartedOneByOne) {
  // What launch does, by hand: the nodes may start before the simulator (they wait for its clock).
  const std::string a = temp_dir("hand_run"), b = temp_dir("hand_dds");
  const std::string scene = kDoors + " --seed 2 --set time.duration=5";
  std::string out;
  ASSERT_EQ(run_cli("run " + scene + " --quiet --force --out " + a, &out), 0) << out;
  const std::string env = "CYCLONEDDS_URI=file://" + kLoopback + " GIBBSFLOCK_DDS_PARTICIPANTS=9 ";
  std::string nodes;
  for (const char* g : {"purple", "orange"})
    for (int k = 0; k < 4; ++k)
      nodes += env + GIBBSFLOCK_CLI + " node " + scene + " --robot " + g + "/" + std::to_string(k) +
               " --domain 104 --quiet --start-timeout 60 > " + b + "_" + g + std::to_string(k) + ".log 2>&1 & ";
  const std::string cmd = "(" + nodes + "sleep 0.5; " + env + GIBBSFLOCK_CLI + " sim " + scene +
                          " --transport dds --domain 104 --quiet --out " + b + " > " + b + "_sim.log 2>&1; echo $? > " +
                          b + "_sim.rc; wait)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read(b + "_sim.rc"), "0\n") << read(b + "_sim.log");
  EXPECT_TRUE(read(a + "/trajectory.csv") == read(b + "/trajectory.csv")) << read(b + "_sim.log");
}
