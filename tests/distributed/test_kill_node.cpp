// A node killed mid-run (SIGKILL, no goodbye): the simulator notices when its
// writer's liveliness lease runs out, the robot brakes to a stop and stays
// there as an obstacle, the event is recorded, and every other robot goes on.
#include "dds_test.hpp"

using namespace gibbsflock::testing;
using namespace gibbsflock::testing::dds;

namespace {
// Robot `id` is at rest, at one place, from `t_stop` to the end.
void expect_stopped_from(const std::vector<Row>& rows, int id, double t_stop) {
  const Row* first = nullptr;
  int checked = 0;
  for (const Row& r : rows) {
    if (r.id != id || r.t < t_stop) continue;
    if (!first) first = &r;
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(r.v[a], 0.0) << "t = " << r.t;
      EXPECT_EQ(r.p[a], first->p[a]) << "t = " << r.t;
    }
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

double distance_moved(const std::vector<Row>& rows, int id, double t0, double t1) {
  const Row *a = nullptr, *b = nullptr;
  for (const Row& r : rows)
    if (r.id == id) {
      if (!a && r.t >= t0) a = &r;
      if (r.t <= t1) b = &r;
    }
  if (!a || !b) return 0.0;
  return std::hypot(b->p[0] - a->p[0], b->p[1] - a->p[1], b->p[2] - a->p[2]);
}

void expect_lost(const nlohmann::json& t, const std::string& robot, double t_min, double t_max) {
  EXPECT_EQ(t["lost_nodes"], 1);
  ASSERT_FALSE(t["events"].empty());
  bool found = false;
  for (const auto& e : t["events"])
    if (e["kind"] == "node_lost") {
      found = true;
      EXPECT_EQ(e["robot"], robot);
      EXPECT_GE(e["t"].get<double>(), t_min);
      EXPECT_LE(e["t"].get<double>(), t_max);
    }
  EXPECT_TRUE(found) << t["events"].dump();
  for (const auto& r : t["per_robot"]) {
    if (r["robot"] == robot) EXPECT_FALSE(r["lost"].is_null());
    else EXPECT_TRUE(r["lost"].is_null()) << r["robot"];
  }
}
}  // namespace

TEST(KillNode, LockstepDoorsGoesOnWithoutTheKilledRobot) {
  // purple/1 dies at t = 30 s, in the crossing between the walls; the others fly on to their goals.
  const std::string dir = temp_dir("kill_lockstep");
  std::string out;
  ASSERT_EQ(launch(kDoors + " --seed 1 --mode lockstep --kill purple/1@30 --out " + dir, 111, &out), 0) << out;
  const auto m = metrics(dir);
  const auto& t = m["transport"];
  // Lockstep: the node dies before its command of step 600; the simulator marks it lost during that tick.
  expect_lost(t, "purple/1", 30.0, 30.0);
  for (const auto& r : t["per_robot"])
    if (r["robot"] != "purple/1") {
      EXPECT_EQ(r["braked_steps"], 0) << r["robot"];
      EXPECT_EQ(r["commands"], 1600) << r["robot"];
    }
  EXPECT_EQ(m["collision_events"], 0) << m["collisions"].dump();
  for (const auto& r : m["robots"])
    if (r["id"] != 1) {
      EXPECT_LT(r["final_goal_distance"].get<double>(), 0.75) << r["id"];
    }
  const auto rows = trajectory(dir);
  expect_stopped_from(rows, 1, 31.5);  // 0.3 m/s at 0.4 m/s^2: at rest within 0.75 s
  for (int id : {0, 2, 3, 4, 5, 6, 7}) EXPECT_GT(distance_moved(rows, id, 30.0, 80.0), 5.0) << id;
}

TEST(KillNode, RealtimeNoticesTheDeadNodeWithinItsLease) {
  const std::string dir = temp_dir("kill_realtime");
  std::string out;
  ASSERT_EQ(launch(kDoors + " --seed 1 --mode realtime --rate 2 --set time.duration=12 --kill orange/2@4 --out " + dir, 112,
                   &out),
            0)
      << out;
  const auto m = metrics(dir);
  const auto& t = m["transport"];
  // Liveliness lease 1 s of wall time = 2 s simulated at rate 2, plus scheduling slack.
  expect_lost(t, "orange/2", 4.0, 7.5);
  EXPECT_EQ(m["collision_events"], 0) << m["collisions"].dump();
  const auto rows = trajectory(dir);
  expect_stopped_from(rows, 6, 9.0);
  for (int id : {0, 1, 2, 3, 4, 5, 7}) EXPECT_GT(distance_moved(rows, id, 4.0, 12.0), 1.0) << id;
}
