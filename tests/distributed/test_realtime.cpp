// Realtime over DDS: the simulator ticks at a wall-clock rate (here scaled x4),
// states and commands go best-effort keep-last-1 keyed by robot, each robot
// applies its newest command; message rates and state ages are in the result.
#include "dds_test.hpp"

using namespace gibbsflock::testing;
using namespace gibbsflock::testing::dds;

TEST(Realtime, DoorsWithGrfHeuristicWithoutSafetyViolation) {
  const std::string dir = temp_dir("realtime");
  std::string out;
  ASSERT_EQ(launch(kDoors + " --controller grf_heuristic --seed 1 --mode realtime --rate 4 --out " + dir, 121, &out), 0)
      << out;
  const auto m = metrics(dir);
  EXPECT_EQ(m["collision_events"], 0) << m["collisions"].dump();
  EXPECT_TRUE(m["success"].get<bool>());
  const auto& t = m["transport"];
  EXPECT_EQ(t["mode"], "realtime");
  EXPECT_EQ(t["rate"], 4.0);
  EXPECT_EQ(t["lost_nodes"], 0);
  // 80 s simulated at x4: at least 20 s of wall time (paced, never faster;
  // no upper bound: a loaded machine may be slower), 8 states per 12.5 ms tick.
  const double wall = t["wall_seconds"].get<double>();
  EXPECT_GT(wall, 19.0);
  const double nominal = 8 * 20.0 * 4.0;  // robots x ticks per simulated second x rate
  EXPECT_GT(t["state_publish_rate_hz"].get<double>(), 0.6 * nominal);
  EXPECT_LT(t["state_publish_rate_hz"].get<double>(), 1.05 * nominal);
  EXPECT_GT(t["command_rate_hz"].get<double>(), 0.5 * nominal);
  EXPECT_GT(t["node_state_rate_hz"].get<double>(), 0.5 * nominal);  // every node hears every robot
  for (const char* k : {"state_age_ticks", "state_age_ms", "command_age_ticks", "command_latency_ms"}) {
    ASSERT_TRUE(t.contains(k)) << k;
    EXPECT_GE(t[k]["mean"].get<double>(), 0.0) << k;
    EXPECT_GE(t[k]["max"].get<double>(), t[k]["mean"].get<double>()) << k;
  }
  EXPECT_GT(t["state_age_ms"]["mean"].get<double>(), 0.0);  // a wall-clock age is never exactly zero
  EXPECT_TRUE(t.contains("stale_robot_steps"));
  EXPECT_TRUE(t.contains("late_ticks"));
  EXPECT_EQ(t["per_robot"].size(), 8u);
}

TEST(Realtime, DoorsNoisyRunsTheSensingModelInEveryNode) {
  // Each node runs the scene's model on the states it has; a node that fell behind records the steps it skipped.
  const std::string dir = temp_dir("realtime_noisy");
  std::string out;
  ASSERT_EQ(launch(kSrc + "/scenarios/doors_noisy.yaml --seed 1 --set time.duration=10 --mode realtime --rate 10 --out " +
                       dir,
                   122, &out),
            0)
      << out;
  const auto m = metrics(dir);
  const auto& t = m["transport"];
  EXPECT_EQ(t["mode"], "realtime");
  EXPECT_EQ(t["lost_nodes"], 0);
  ASSERT_TRUE(t.contains("sensing"));
  EXPECT_GT(t["sensing"]["states_heard"].get<int64_t>(), 0);
  EXPECT_GT(t["sensing"]["mean_age"].get<double>(), 0.0);  // at least the scene's one step of delay
  ASSERT_EQ(t["per_robot"].size(), 8u);
  for (const auto& r : t["per_robot"]) EXPECT_GT(r["node"]["sensing"]["states_heard"].get<int64_t>(), 0) << r["robot"];
  EXPECT_TRUE(m.contains("sensing"));  // the simulator's model on the true states, as `run` reports it
}
