// Receive-side message loss (--loss): each node drops each other robot's state
// with a seeded draw per (tick, observer, robot) and uses the last state it
// kept (with its age) while younger than --max-age. In lockstep the losses are
// reproducible: the same run twice writes the same bytes.
#include "dds_test.hpp"

using namespace gibbsflock::testing;
using namespace gibbsflock::testing::dds;

TEST(Loss, TenPercentOnDoorsIsCountedReproducibleAndSafe) {
  const std::string run_dir = temp_dir("loss_run"), a = temp_dir("loss_a"), b = temp_dir("loss_b");
  std::string out;
  ASSERT_EQ(run_cli("run " + kDoors + " --seed 1 --quiet --force --out " + run_dir, &out), 0) << out;
  ASSERT_EQ(launch(kDoors + " --seed 1 --mode lockstep --loss 0.1 --out " + a, 131, &out), 0) << out;
  ASSERT_EQ(launch(kDoors + " --seed 1 --mode lockstep --loss 0.1 --out " + b, 131, &out), 0) << out;
  const std::string ta = read(a + "/trajectory.csv");
  EXPECT_TRUE(ta == read(b + "/trajectory.csv")) << "lockstep with loss is not reproducible";
  EXPECT_FALSE(ta == read(run_dir + "/trajectory.csv")) << "the loss changed nothing";
  const auto m = metrics(a);
  const auto& t = m["transport"];
  EXPECT_NEAR(t["loss_rate"].get<double>(), 0.1, 0.02);
  EXPECT_GT(t["states_lost"].get<int64_t>(), 0);
  EXPECT_GT(t["states_held"].get<int64_t>(), 0);
  EXPECT_GT(t["state_age_ticks"]["mean"].get<double>(), 0.0);
  EXPECT_GE(t["state_age_ticks"]["max"].get<double>(), 1.0);
  EXPECT_EQ(t["timeouts"], 0);
  EXPECT_EQ(m["collision_events"], 0) << m["collisions"].dump();
  EXPECT_TRUE(m["success"].get<bool>());
}
