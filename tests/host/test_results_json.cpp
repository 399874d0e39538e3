// metrics.json's writer and reader (framework/src/results_json.cpp) by hand-set
// values: the transport's block (TransportStats) and the groups' order survive
// a round trip byte for byte, and the derived figures are worked out by hand.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "gibbsflock/metrics.hpp"

using namespace gibbsflock;
using nlohmann::json;

namespace {

GroupResult group(const std::string& name, int count) {
  GroupResult g;
  g.name = name;
  g.count = count;
  g.controller = "apf_heuristic";
  g.reference_type = "waypoints";
  return g;
}

// A run of two robots in groups `zeta` and `alpha` (not in name order), without a transport.
RunMetrics two_robots() {
  RunMetrics m;
  m.scene = "hand";
  m.seed = 7;
  m.dt = 0.05;
  m.steps = 20;
  m.simulated_time = 1.0;
  for (int i = 0; i < 2; ++i) {
    RobotResult r;
    r.id = i;
    r.group = i == 0 ? "zeta" : "alpha";
    r.L = 0.25 * (i + 1);
    m.robots.push_back(r);
  }
  m.groups = {group("zeta", 1), group("alpha", 1)};
  return m;
}

MeanMax mean_max(double mean, double max) {
  MeanMax m;
  m.mean = mean;
  m.max = max;
  return m;
}

RobotLinkStats link_of(const std::string& robot, int64_t commands) {
  RobotLinkStats r;
  r.robot = robot;
  r.commands = commands;
  r.braked_steps = 2;
  r.command_latency_ms = mean_max(0.125, 0.5);
  r.node.states_received = 40;
  r.node.state_rate_hz = 37.5;
  r.node.states_used = 20;
  r.node.state_age_ticks = mean_max(0.0, 0.0);
  r.node.state_age_ms = mean_max(0.75, 2.25);
  return r;
}

// What a lockstep transport of the two robots might have counted; robot 1's node was lost.
LinkStats lockstep() {
  LinkStats l;
  l.mode = "lockstep";
  l.domain = 77;
  l.timeout = 5.0;
  l.timeouts = 3;
  l.robots = 2;
  l.wall_seconds = 1.5;
  l.wait_per_step = 0.0625;
  l.ticks_published = 4;
  l.states_published = 40;
  l.state_publish_rate_hz = 40 / 1.5;
  l.commands_received = 37;
  l.command_rate_hz = 37 / 1.5;
  l.braked_robot_steps = 4;
  l.command_latency_ms = mean_max(0.125, 0.5);
  l.lost_nodes = 1;
  l.node_state_rate_hz = 37.5;
  l.states_received_by_nodes = 80;
  l.states_used = 40;
  l.state_age_ticks = mean_max(0.0, 0.0);
  l.state_age_ms = mean_max(0.75, 2.25);
  l.state_age_ms.p95_of_oldest_per_command = 2.0;
  l.events.push_back(TransportEvent{"timeout", "alpha/0", 17, 0.85, "no command within 5.000000 s: braked"});
  l.events.push_back(TransportEvent{"node_lost", "alpha/0", 19, 0.95, "no command for 3 ticks in a row"});
  l.per_robot = {link_of("zeta/0", 20), link_of("alpha/0", 17)};
  for (RobotLinkStats& r : l.per_robot) r.timeouts = 0;
  l.per_robot[1].timeouts = 3;
  l.per_robot[1].lost = NodeLoss{19, 0.95, "no command for 3 ticks in a row"};
  return l;
}

std::set<std::string> keys(const json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

// The text, read back and written again: the same bytes.
void expect_round_trip(const RunMetrics& m) {
  const std::string text = to_json(m);
  EXPECT_EQ(to_json(metrics_from_json(text, "hand.json")), text);
}

}  // namespace

TEST(ResultsJson, LockstepTransportHasTheKeysOfBeforeAndRoundTrips) {
  RunMetrics m = two_robots();
  m.transport = TransportStats{"dds", lockstep()};
  expect_round_trip(m);
  const json t = json::parse(to_json(m)).at("transport");
  // The keys framework/dds wrote before the block was typed (lockstep, exact sensing).
  EXPECT_EQ(keys(t), (std::set<std::string>{
                         "name", "mode", "domain", "timeout", "timeouts", "robots", "wall_seconds", "wait_per_step",
                         "ticks_published", "states_published", "state_publish_rate_hz", "commands_received",
                         "command_rate_hz", "braked_robot_steps", "command_latency_ms", "lost_nodes",
                         "node_state_rate_hz", "states_received_by_nodes", "states_used", "states_held", "states_lost",
                         "loss_rate", "robots_dropped", "state_age_ticks", "state_age_ms", "events", "per_robot"}));
  EXPECT_EQ(keys(t["state_age_ms"]), (std::set<std::string>{"mean", "max", "p95_of_oldest_per_command"}));
  EXPECT_EQ(keys(t["state_age_ticks"]), (std::set<std::string>{"mean", "max"}));
  EXPECT_EQ(keys(t["per_robot"][0]), (std::set<std::string>{"robot", "commands", "braked_steps", "timeouts",
                                                             "command_latency_ms", "lost", "node"}));
  EXPECT_EQ(keys(t["per_robot"][0]["node"]),
            (std::set<std::string>{"states_received", "state_rate_hz", "states_used", "states_held", "states_lost",
                                   "robots_dropped", "state_age_ticks", "state_age_ms"}));
  EXPECT_EQ(keys(t["events"][0]), (std::set<std::string>{"kind", "robot", "step", "t", "detail"}));
  EXPECT_TRUE(t["per_robot"][0]["lost"].is_null());
  EXPECT_EQ(t["per_robot"][1]["lost"],
            (json{{"step", 19}, {"t", 0.95}, {"reason", "no command for 3 ticks in a row"}}));
  EXPECT_EQ(t["per_robot"][1]["robot"], "alpha/0");  // robot order, not name order
  EXPECT_EQ(t["timeout"].dump(), "5.0");             // a double stays one
  EXPECT_EQ(t["domain"].dump(), "77");
  EXPECT_EQ(t["state_age_ticks"]["max"].dump(), "0.0");
}

TEST(ResultsJson, TransportReadsBackIntoTheSameStats) {
  RunMetrics m = two_robots();
  m.transport = TransportStats{"dds", lockstep()};
  const RunMetrics back = metrics_from_json(to_json(m), "hand.json");
  ASSERT_TRUE(back.transport && back.transport->link);
  const LinkStats& l = *back.transport->link;
  EXPECT_EQ(back.transport->name, "dds");
  EXPECT_EQ(l.mode, "lockstep");
  EXPECT_EQ(l.domain, 77);
  EXPECT_EQ(l.timeout, 5.0);
  EXPECT_EQ(l.timeouts, 3);
  EXPECT_FALSE(l.rate || l.hold || l.late_ticks || l.stale_robot_steps || l.command_age_ticks);
  EXPECT_EQ(l.state_publish_rate_hz, 40 / 1.5);
  EXPECT_EQ(l.state_age_ms.p95_of_oldest_per_command, 2.0);
  EXPECT_FALSE(l.state_age_ticks.p95_of_oldest_per_command);
  ASSERT_EQ(l.events.size(), 2u);
  EXPECT_EQ(l.events[1].kind, "node_lost");
  EXPECT_EQ(l.events[1].step, 19);
  ASSERT_EQ(l.per_robot.size(), 2u);
  EXPECT_EQ(l.per_robot[0].robot, "zeta/0");
  EXPECT_FALSE(l.per_robot[0].lost);
  ASSERT_TRUE(l.per_robot[1].lost);
  EXPECT_EQ(l.per_robot[1].lost->t, 0.95);
  EXPECT_EQ(l.per_robot[1].node.state_age_ms.max, 2.25);
  EXPECT_FALSE(l.sensing || l.per_robot[0].node.sensing);
}

TEST(ResultsJson, RealtimeTransportWithSensingModels) {
  RunMetrics m = two_robots();
  LinkStats l = lockstep();
  l.mode = "realtime";
  l.timeout = std::nullopt;
  l.timeouts = std::nullopt;
  l.rate = 2.0;
  l.hold = 0.5;
  l.late_ticks = 1;
  l.stale_robot_steps = 6;
  l.command_age_ticks = mean_max(1.25, 3.0);
  // heard 3, lost 1, held 1, ages summing to 2 s: loss rate 1 / (3 + 1) = 0.25, mean age 2 / (3 + 1) = 0.5.
  l.sensing = SensingStats{3, 1, 1, 0, 2.0, 1.5};
  for (RobotLinkStats& r : l.per_robot) {
    r.timeouts = std::nullopt;
    r.stale_steps = 3;
    r.command_age_ticks = mean_max(1.25, 3.0);
    r.node.sensing = SensingStats{6, 2, 0, 2, 0.75, 0.25};  // loss 2 / 8, mean age 0.75 / 6
  }
  m.transport = TransportStats{"dds", l};
  expect_round_trip(m);
  const json t = json::parse(to_json(m)).at("transport");
  EXPECT_FALSE(t.contains("timeout") || t.contains("timeouts") || t["per_robot"][0].contains("timeouts"));
  EXPECT_EQ(t["rate"], 2.0);
  EXPECT_EQ(t["stale_robot_steps"], 6);
  EXPECT_EQ(t["per_robot"][1]["stale_steps"], 3);
  EXPECT_EQ(t["per_robot"][1]["command_age_ticks"], (json{{"mean", 1.25}, {"max", 3.0}}));
  EXPECT_EQ(t["sensing"], (json{{"states_heard", 3}, {"states_lost", 1}, {"states_held", 1}, {"states_dropped", 0},
                                {"loss_rate", 0.25}, {"mean_age", 0.5}, {"max_age_seen", 1.5}}));
  EXPECT_EQ(t["per_robot"][0]["node"]["sensing"]["loss_rate"], 0.25);
  EXPECT_EQ(t["per_robot"][0]["node"]["sensing"]["mean_age"], 0.125);
  const RunMetrics back = metrics_from_json(to_json(m), "hand.json");
  ASSERT_TRUE(back.transport->link->sensing);
  EXPECT_EQ(back.transport->link->sensing->sum_age, 2.0);  // the mean age times the states used
  EXPECT_EQ(back.transport->link->per_robot[0].node.sensing->dropped, 2);
}

TEST(ResultsJson, TransportWithoutFiguresWritesItsName) {
  RunMetrics m = two_robots();
  m.transport = TransportStats{"nodes_in_process", std::nullopt};
  expect_round_trip(m);
  EXPECT_EQ(json::parse(to_json(m)).at("transport"), (json{{"name", "nodes_in_process"}}));
  const RunMetrics back = metrics_from_json(to_json(m), "hand.json");
  ASSERT_TRUE(back.transport);
  EXPECT_FALSE(back.transport->link);
  EXPECT_FALSE(metrics_from_json(to_json(two_robots()), "hand.json").transport);  // in-process: none
}

TEST(ResultsJson, GroupsKeepTheRunsOrder) {
  const RunMetrics m = two_robots();
  const std::string text = to_json(m);
  EXPECT_LT(text.find("\"zeta\": {"), text.find("\"alpha\": {"));  // the run's order, not the names'
  const RunMetrics back = metrics_from_json(text, "hand.json");
  ASSERT_EQ(back.groups.size(), 2u);
  EXPECT_EQ(back.groups[0].name, "zeta");
  EXPECT_EQ(back.groups[1].name, "alpha");
  EXPECT_EQ(to_json(back), text);
}
