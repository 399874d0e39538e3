// run_scene's sinks (docs/results.md): the trajectory in memory equals the
// folder's trajectory.csv number for number, caller observers see every step
// once, and metrics.json reads back into the same RunMetrics.
#include <gtest/gtest.h>

#include <charconv>
#include <filesystem>
#include <sstream>

#include "gibbsflock/run.hpp"
#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {

LoadedScene doors(const std::vector<std::string>& sets) {
  SceneOptions o;
  for (const auto& s : sets) o.overrides.push_back(parse_override(s));
  return load_scene(std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/doors.yaml", o, gibbsflock::testing::registry());
}

struct CountingObserver : StepObserver {
  int64_t steps = 0, finishes = 0, last = -1;
  void on_step(const Simulation&, const StepView& v) override {
    EXPECT_EQ(v.step, last + 1);
    last = v.step;
    ++steps;
  }
  void on_finish(const Simulation&, std::span<const RobotState>, const Perception&) override { ++finishes; }
};

double number(const std::string& s) {
  double x = 0;
  std::from_chars(s.data(), s.data() + s.size(), x);
  return x;
}

TEST(RunApi, MemoryTrajectoryEqualsTheFolderAndObserversSeeEveryStep) {
  const LoadedScene scene = doors({"time.duration=10", "output.record_every=3"});
  const std::string dir = gibbsflock::testing::temp_dir("run_api");
  CountingObserver counter;
  RunOptions o;
  o.out_dir = dir;
  o.force = true;
  o.keep_trajectory = true;
  o.observers = {&counter};
  const RunResult r = run_scene(scene, gibbsflock::testing::registry(), o);
  EXPECT_EQ(counter.steps, 200);
  EXPECT_EQ(counter.finishes, 1);
  const Trajectory& tr = r.trajectory;
  ASSERT_EQ(tr.robots, 8);
  ASSERT_EQ(tr.t.size(), 67u + 1u);  // steps 0, 3, ..., 198 and the final state
  std::istringstream csv(gibbsflock::testing::read_file(dir + "/trajectory.csv"));
  std::string line;
  std::getline(csv, line);  // header
  size_t row = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 15u);
    const size_t k = row / 8;
    EXPECT_EQ(number(f[0]), tr.t[k]);
    const RobotState& x = tr.states[row];
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(number(f[3 + a]), x.p[a]) << "row " << row;
      EXPECT_EQ(number(f[6 + a]), x.v[a]);
      EXPECT_EQ(number(f[9 + a]), tr.u_cmd[row][a]);
      EXPECT_EQ(number(f[12 + a]), tr.u_applied[row][a]);
    }
    ++row;
  }
  EXPECT_EQ(row, tr.states.size());
}

TEST(RunApi, NoFolderWritesNothingAndGivesTheSameMetrics) {
  const LoadedScene scene = doors({"time.duration=8"});
  RunOptions mem;
  const RunResult a = run_scene(scene, gibbsflock::testing::registry(), mem);
  EXPECT_TRUE(a.out_dir.empty());
  EXPECT_TRUE(a.trajectory.t.empty());
  RunOptions folder;
  folder.out_dir = gibbsflock::testing::temp_dir("run_api_folder");
  folder.force = true;
  const RunResult b = run_scene(scene, gibbsflock::testing::registry(), folder);
  // Everything but the wall-clock figures.
  RunMetrics ma = a.metrics, mb = b.metrics;
  ma.timing = mb.timing = TimingResult{};
  for (RunMetrics* m : {&ma, &mb})
    for (auto& g : m->groups) g.reference_build_seconds = 0;
  EXPECT_EQ(to_json(ma), to_json(mb));
}

TEST(RunApi, MetricsJsonReadsBackIntoTheSameMetrics) {
  const LoadedScene scene = doors({"time.duration=8"});
  const RunResult r = run_scene(scene, gibbsflock::testing::registry(), RunOptions{});
  const RunMetrics back = metrics_from_json(r.metrics_json, "metrics.json");
  EXPECT_EQ(to_json(back), r.metrics_json);
  // doors lists purple before orange: the groups keep the scene's order, not their names'.
  ASSERT_EQ(back.groups.size(), 2u);
  EXPECT_EQ(back.groups[0].name, "purple");
  EXPECT_LT(r.metrics_json.find("\"purple\": {"), r.metrics_json.find("\"orange\": {"));
  EXPECT_EQ(back.schema, kResultsSchema);
  EXPECT_THROW(metrics_from_json("{\"schema\": 99}", "x.json"), std::runtime_error);
  EXPECT_THROW(metrics_from_json("not json", "x.json"), std::runtime_error);
}

}  // namespace
