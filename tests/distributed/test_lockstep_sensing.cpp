// Lockstep over DDS with a sensing model (scenarios/doors_noisy.yaml: noise,
// a step of delay, packet loss): every node runs the scene's model on the
// states it heard, for its own robot and its group, with the simulator's seeded
// streams, so the distributed run writes exactly the in-process run's bytes.
#include "dds_test.hpp"

using namespace gibbsflock::testing;
using namespace gibbsflock::testing::dds;

namespace {
const std::string kDoorsNoisy = kSrc + "/scenarios/doors_noisy.yaml";

// metrics.json without its wall-clock figures (timing, each group's *_seconds) and the transport block.
nlohmann::json without_timing(nlohmann::json m) {
  m.erase("timing");
  m.erase("transport");
  for (auto& [name, g] : m["groups"].items()) {
    std::vector<std::string> timed;
    for (const auto& [k, v] : g.items())
      if (k.size() > 8 && k.compare(k.size() - 8, 8, "_seconds") == 0) timed.push_back(k);
    for (const auto& k : timed) g.erase(k);
  }
  return m;
}

// The counters of a `sensing` block (metrics.json's, or the transport's summed over the nodes).
nlohmann::json counters(const nlohmann::json& s) {
  nlohmann::json c;
  for (const char* k : {"states_heard", "states_lost", "states_held", "states_dropped", "loss_rate", "mean_age",
                        "max_age_seen"})
    c[k] = s.at(k);
  return c;
}
}  // namespace

TEST(LockstepSensing, DoorsNoisyIsByteIdenticalToRun) {
  // The whole 80 s scene (a few seconds of wall time on loopback).
  const std::string a = temp_dir("lss_run"), b = temp_dir("lss_dds"), c = temp_dir("lss_run_short");
  const std::string scene = kDoorsNoisy + " --seed 1";
  std::string out;
  ASSERT_EQ(run_cli("run " + scene + " --quiet --force --out " + a, &out), 0) << out;
  ASSERT_EQ(launch(scene + " --mode lockstep --out " + b, 141, &out), 0) << out;
  const std::string ta = read(a + "/trajectory.csv");
  ASSERT_GT(ta.size(), 1000u);
  EXPECT_TRUE(ta == read(b + "/trajectory.csv")) << "trajectory.csv differs";
  EXPECT_EQ(read(a + "/config.yaml"), read(b + "/config.yaml"));
  EXPECT_EQ(read(a + "/scene.json"), read(b + "/scene.json"));
  const auto ma = metrics(a), mb = metrics(b);
  ASSERT_TRUE(ma.contains("sensing"));
  EXPECT_GT(ma["sensing"]["states_lost"].get<int64_t>(), 0);
  const auto fa = without_timing(ma), fb = without_timing(mb);
  for (const auto& [k, v] : fa.items()) EXPECT_EQ(v, fb[k]) << k;
  EXPECT_EQ(fa, fb);
  const auto& t = mb["transport"];
  EXPECT_EQ(t["mode"], "lockstep");
  EXPECT_EQ(t["timeouts"], 0);
  EXPECT_EQ(t["lost_nodes"], 0);
  EXPECT_EQ(t["braked_robot_steps"], 0);
  EXPECT_EQ(t["states_lost"], 0);  // no --loss: every node heard every state
  // What the nodes' models counted for their robots: what the simulator's model
  // counts over the same steps (the simulator's own block also has the last state's
  // perception, which no node answers: `run` one step shorter has the same steps).
  ASSERT_EQ(run_cli("run " + scene + " --set time.duration=79.95 --quiet --force --out " + c, &out), 0) << out;
  ASSERT_TRUE(t.contains("sensing"));
  EXPECT_EQ(counters(t["sensing"]), counters(metrics(c)["sensing"]));
  ASSERT_EQ(t["per_robot"].size(), 8u);
  for (const auto& r : t["per_robot"]) EXPECT_GT(r["node"]["sensing"]["states_heard"].get<int64_t>(), 0) << r["robot"];
}

TEST(LockstepSensing, WithLossTheModelRunsOnWhatTheNodeKeptReproducibly) {
  // --loss drops DDS states first; the scene's model then perceives what each node kept.
  const std::string a = temp_dir("lssl_a"), b = temp_dir("lssl_b"), r = temp_dir("lssl_run");
  const std::string scene = kDoorsNoisy + " --seed 2 --set time.duration=20";
  std::string out;
  ASSERT_EQ(run_cli("run " + scene + " --quiet --force --out " + r, &out), 0) << out;
  ASSERT_EQ(launch(scene + " --mode lockstep --loss 0.1 --out " + a, 142, &out), 0) << out;
  ASSERT_EQ(launch(scene + " --mode lockstep --loss 0.1 --out " + b, 142, &out), 0) << out;
  const std::string ta = read(a + "/trajectory.csv");
  EXPECT_TRUE(ta == read(b + "/trajectory.csv")) << "lockstep with both losses is not reproducible";
  EXPECT_FALSE(ta == read(r + "/trajectory.csv")) << "--loss changed nothing";
  const auto m = metrics(a);
  const auto& t = m["transport"];
  EXPECT_NEAR(t["loss_rate"].get<double>(), 0.1, 0.03);
  EXPECT_GT(t["states_held"].get<int64_t>(), 0);
  EXPECT_GT(t["sensing"]["states_lost"].get<int64_t>(), 0);
  EXPECT_NEAR(t["sensing"]["loss_rate"].get<double>(), 0.05, 0.03);  // the scene's packet_loss, drawn apart
  EXPECT_EQ(t["timeouts"], 0);
  EXPECT_EQ(m["collision_events"], 0) << m["collisions"].dump();
}
