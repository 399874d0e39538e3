// The command line as a user meets it: validate, plugins, run, exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/plugin_test.hpp"

namespace fs = std::filesystem;
using gibbsflock::testing::run_cli;

namespace {
const std::string kSrc = GIBBSFLOCK_SOURCE_DIR;
std::string read(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST(Cli, ValidatesEveryShippedSceneAndPreset) {
  int files = 0;
  for (const auto& dir : {kSrc + "/scenarios", kSrc + "/scenarios/controllers"})
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() != ".yaml") continue;
      ++files;
      std::string out;
      EXPECT_EQ(run_cli("validate " + e.path().string(), &out), 0) << out;
      EXPECT_NE(out.find("OK " + e.path().string()), std::string::npos) << out;
    }
  EXPECT_GE(files, 6);
}

TEST(Cli, MisspeltKeyInACopyOfDoors) {
  const std::string dir = gibbsflock::testing::temp_dir("cli_typo");
  std::string text = read(kSrc + "/scenarios/doors.yaml");
  const auto pos = text.find("sensing_radius");
  text.replace(pos, 14, "sensing_radius_");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
  std::ofstream(dir + "/doors.yaml") << text;
  std::string out;
  EXPECT_EQ(run_cli("validate " + dir + "/doors.yaml", &out), 2) << out;
  EXPECT_NE(out.find(dir + "/doors.yaml:" + std::to_string(line) + ":"), std::string::npos) << out;
  EXPECT_NE(out.find("did you mean 'sensing_radius'"), std::string::npos) << out;
}

TEST(Cli, PluginsListsEveryPluginWithParameters) {
  std::string out;
  ASSERT_EQ(run_cli("plugins", &out), 0) << out;
  for (const char* t : {"energy inter_robot", "energy obstacle_repulsion", "energy obstacle_direction", "energy goal_position",
                        "energy goal_velocity", "obstacle door_walls", "obstacle boxes", "obstacle cylinders",
                        "obstacle moving_spheres", "reference waypoints", "controller apf_heuristic"})
    EXPECT_NE(out.find(t), std::string::npos) << t;
  EXPECT_NE(out.find("k_a (number) default 12"), std::string::npos) << out;
  ASSERT_EQ(run_cli("plugins --describe goal_velocity", &out), 0);
  EXPECT_NE(out.find("k_rv"), std::string::npos);
  EXPECT_EQ(out.find("inter_robot"), std::string::npos);
  EXPECT_EQ(run_cli("plugins --describe no_such_plugin", &out), 2);
}

TEST(Cli, HelpEverywhere) {
  std::string out;
  for (const char* cmd : {"--help", "run --help", "validate --help", "plugins --help"}) {
    EXPECT_EQ(run_cli(cmd, &out), 0) << cmd;
    EXPECT_NE(out.find("Usage"), std::string::npos) << cmd << out;
  }
  EXPECT_NE(out.find("Exit codes"), std::string::npos) << out;  // the footer documents them
}

TEST(Cli, ExitCodes) {
  const std::string dir = gibbsflock::testing::temp_dir("cli_codes");
  std::string out;
  EXPECT_EQ(run_cli("run", &out), 2) << out;                                   // missing scene
  EXPECT_EQ(run_cli("run " + dir + "/none.yaml", &out), 2) << out;             // missing file
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run " + kSrc + "/scenarios/doors.yaml --set groups.pink.count=2", &out), 2) << out;
  const std::string args = "run " + kSrc + "/scenarios/doors.yaml --controller apf_heuristic --set time.duration=1 --quiet --out " + dir + "/r";
  EXPECT_EQ(run_cli(args, &out), 0) << out;
  EXPECT_TRUE(fs::exists(dir + "/r/metrics.json"));
  EXPECT_EQ(run_cli(args, &out), 5) << out;  // exists, no --force
  EXPECT_NE(out.find("--force"), std::string::npos) << out;
  EXPECT_EQ(run_cli(args + " --force", &out), 0) << out;
}

TEST(Cli, SweepWritesJsonAndMarkdownPerValue) {
  const std::string dir = gibbsflock::testing::temp_dir("cli_sweep");
  std::string out;
  ASSERT_EQ(run_cli("run " + kSrc + "/scenarios/doors.yaml --set time.duration=2 --sweep 'groups.*.controller.sampler.k_u=0.1,0.5' "
                    "--seeds 1-2 --quiet --out " + dir + "/s", &out), 0) << out;
  const std::string j = read(dir + "/s/sweep.json");
  EXPECT_NE(j.find("\"parameter\": \"groups.*.controller.sampler.k_u\""), std::string::npos) << j;
  for (const char* d : {"/s/value0/seed1/metrics.json", "/s/value0/seed2/metrics.json", "/s/value1/seed2/metrics.json"})
    EXPECT_TRUE(fs::exists(dir + d)) << d;
  EXPECT_NE(read(dir + "/s/sweep.md").find("| 0.5 |"), std::string::npos);
  // A wider cone gives more candidates per step: the swept value really reached the controller.
  const auto c0 = read(dir + "/s/value0/seed1/metrics.json"), c1 = read(dir + "/s/value1/seed1/metrics.json");
  auto candidates = [](const std::string& m) {
    const auto k = m.find("\"candidates_per_robot_step\":");
    return std::stod(m.substr(k + 28));
  };
  EXPECT_LT(candidates(c0), candidates(c1));
  EXPECT_EQ(run_cli("run " + kSrc + "/scenarios/doors.yaml --seeds 1-2 --out " + dir + "/t", &out), 2) << out;  // --seeds needs --sweep
}

// --commands nodes: every robot's command from its own node, the same trajectory as the
// in-process default. Progress is a step observer: without a terminal, a line per 10 % of
// the steps (20 steps: every second one), the first at step 2.
TEST(Cli, RunWithNodesEqualsTheDefaultAndPrintsItsProgress) {
  const std::string dir = gibbsflock::testing::temp_dir("cli_nodes");
  const std::string args = "run " + kSrc + "/scenarios/doors.yaml --set time.duration=1 --threads 1 --out " + dir;
  std::string out;
  ASSERT_EQ(run_cli(args + "/a --quiet", &out), 0) << out;
  EXPECT_EQ(out.find("progress:"), std::string::npos) << out;
  ASSERT_EQ(run_cli(args + "/b --commands nodes", &out), 0) << out;
  std::string expected;
  for (int k = 2; k <= 20; k += 2)
    expected += "progress: " + std::to_string(5 * k) + "% (step " + std::to_string(k) + "/20)\n";
  EXPECT_EQ(out.substr(0, expected.size()), expected) << out;
  EXPECT_EQ(out.find("progress:", expected.size()), std::string::npos) << out;
  ASSERT_FALSE(read(dir + "/a/trajectory.csv").empty());
  EXPECT_EQ(read(dir + "/a/trajectory.csv"), read(dir + "/b/trajectory.csv"));
  EXPECT_EQ(run_cli(args + "/c --commands elsewhere", &out), 2) << out;
  EXPECT_NE(out.find("expected in-process or nodes"), std::string::npos) << out;
  EXPECT_EQ(run_cli(args + "/d --commands nodes --sweep time.duration=1,2", &out), 2) << out;
  EXPECT_NE(out.find("not with --sweep"), std::string::npos) << out;
}
