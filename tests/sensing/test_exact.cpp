// The `exact` sensing plugin (plugins/sensing/exact.cpp): the paper's setting.
// No section, `type: exact` and the noisy model at zero are the same run; the
// controllers get the truth itself (no copy) with a non-zero snapshot, so a
// group shares its clique work; a robot's node gives the in-process commands.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gibbsflock/run.hpp"
#include "gibbsflock/sensing_model.hpp"
#include "gibbsflock/simulator.hpp"
#include "support/nodes_in_process.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

LoadedScene doors(const std::vector<std::string>& sets) {
  SceneOptions o;
  for (const auto& s : sets) o.overrides.push_back(parse_override(s));
  return load_scene(kScenes + "/doors.yaml", o, gibbsflock::testing::registry());
}

struct RunFiles {
  std::string trajectory;
  nlohmann::json metrics;  // without timing and provenance
  nlohmann::json plugins;  // provenance.plugins: which libraries flew
};

RunFiles run(const LoadedScene& s, const std::string& tag) {
  RunOptions opts;
  opts.out_dir = gibbsflock::testing::temp_dir(tag);
  run_scene(s, gibbsflock::testing::registry(), opts);
  nlohmann::json m = nlohmann::json::parse(gibbsflock::testing::read_file(opts.out_dir + "/metrics.json"));
  m.erase("timing");
  for (auto& [name, g] : m["groups"].items()) g.erase("reference_build_seconds");
  const nlohmann::json plugins = m["provenance"]["plugins"];
  m.erase("provenance");
  return {gibbsflock::testing::read_file(opts.out_dir + "/trajectory.csv"), m, plugins};
}
}  // namespace

TEST(Exact, DeclaresNothingAndIsExact) {
  const PluginInfo* info = gibbsflock::testing::registry().find("sensing", "exact");
  ASSERT_NE(info, nullptr);
  EXPECT_TRUE(info->parameters.empty());
  EXPECT_TRUE(gibbsflock::testing::make<SensingModel>("{type: exact}")->exact());
  try {
    gibbsflock::testing::make<SensingModel>("{type: exact, delay: 0.05}");
    FAIL() << "a noise option under exact was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'delay'; this entry takes no parameters"), std::string::npos)
        << e.what();
  }
}

TEST(Exact, ItsViewIsTheTruth) {
  // What a host that asked anyway would get: the neighbours' true states, the true beta-points.
  auto model = gibbsflock::testing::make<SensingModel>("{type: exact}");
  const std::vector<RobotState> states = {{Vec3(0, 0, 1), Vec3(0.1, 0, 0)},
                                          {Vec3(0.3, 0, 1), Vec3(0, 0.2, 0)},
                                          {Vec3(0, 0.4, 1), Vec3(0, 0, 0.1)}};
  const std::vector<Vec3> u_prev = {Vec3(0, 0, 0), Vec3(0.1, 0.2, 0.3), Vec3(0, 0, 0)};
  const std::vector<int> group = {0, 0, 1}, neighbours = {1}, others = {2};
  const std::vector<uint8_t> observers = {1, 1, 1};
  model->start(SensingStart{states, group, observers});
  BetaPoint wall;
  wall.p = Vec3(0, -0.2, 1);
  BetaPoint robot;
  robot.p = states[2].p;
  robot.v = states[2].v;
  robot.radius = 0.12;
  robot.dynamic = true;
  const std::vector<BetaPoint> truth_obstacles = {wall, robot};
  const SensingInput in{7, 0.35, states, u_prev, {}};
  model->record(in);
  std::vector<Agent> nb;
  std::vector<BetaPoint> obs;
  SensingStats stats;
  model->view(in, SensingTruth{0, neighbours, others, truth_obstacles}, nb, obs, stats);
  ASSERT_EQ(nb.size(), 1u);
  EXPECT_EQ(nb[0].id, 1);
  EXPECT_EQ(nb[0].state.p, states[1].p);
  EXPECT_EQ(nb[0].state.v, states[1].v);
  EXPECT_EQ(nb[0].u_prev, u_prev[1]);
  EXPECT_EQ(nb[0].age, 0.0);
  ASSERT_EQ(obs.size(), 2u);
  EXPECT_EQ(obs[0].p, wall.p);
  EXPECT_EQ(obs[1].p, robot.p);
  EXPECT_EQ(stats.heard, 2);
  EXPECT_EQ(stats.lost, 0);
}

TEST(Exact, NoSectionTypeExactAndZeroNoiseAreTheSameRun) {
  const LoadedScene none = doors({"time.duration=25"});
  const LoadedScene exact = doors({"time.duration=25", "sensing.type=exact"});
  const LoadedScene zero = doors({"time.duration=25", "sensing.position_noise=0"});
  EXPECT_EQ(none.params.get_plugin("sensing").type, "exact");
  EXPECT_EQ(exact.params.get_plugin("sensing").type, "exact");
  EXPECT_EQ(zero.params.get_plugin("sensing").type, "noisy");
  EXPECT_NE(effective_config_yaml(none).find("sensing:\n  type: exact"), std::string::npos) << effective_config_yaml(none);
  const RunFiles a = run(none, "exact_none"), b = run(exact, "exact_exact"), c = run(zero, "exact_zero");
  ASSERT_FALSE(a.trajectory.empty());
  EXPECT_EQ(a.trajectory, b.trajectory);
  EXPECT_EQ(a.trajectory, c.trajectory);
  EXPECT_EQ(a.metrics, b.metrics);
  EXPECT_EQ(a.metrics, c.metrics);
  // The same result, but not the same plugins: the provenance says which sensing model flew.
  EXPECT_EQ(a.plugins, b.plugins);
  const auto sensing_type = [](const nlohmann::json& plugins) {
    for (const auto& p : plugins)
      if (p["kind"] == "sensing") return p["type"].get<std::string>();
    return std::string("(none)");
  };
  EXPECT_EQ(sensing_type(a.plugins), "exact");
  EXPECT_EQ(sensing_type(c.plugins), "noisy");
  EXPECT_FALSE(a.metrics.contains("sensing"));  // exact: no sensing block, as before
  // The fast path: the group shares clique work (grf_heuristic's share_cliques), which imperfect sensing cannot.
  EXPECT_GT(a.metrics["controller_stats"]["reused_evaluation_share"].get<double>(), 0.0);
  const RunFiles noisy = run(doors({"time.duration=25", "sensing.position_noise=0.01"}), "exact_noisy");
  EXPECT_EQ(noisy.metrics["controller_stats"]["reused_evaluation_share"].get<double>(), 0.0);
}

TEST(Exact, ControllersGetTheTruthItselfWithASnapshot) {
  const LoadedScene s = doors({"sensing.type=exact"});
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  EXPECT_TRUE(sim.sensing_model().exact());
  for (int k = 0; k < 200; ++k) sim.step();
  sim.sense();
  for (int i = 0; i < sim.robot_count(); ++i) {
    EXPECT_EQ(sim.perceived(i).data(), sim.truth().obstacles[static_cast<size_t>(i)].data());  // no copy
    const Observation obs = sim.observation(i);
    EXPECT_NE(obs.snapshot, 0u);
    ASSERT_EQ(obs.clique.size(), sim.neighbours(i).size() + 1);
    for (const Agent& a : obs.clique) {
      EXPECT_EQ(a.state.p, sim.states()[static_cast<size_t>(a.id)].p);
      EXPECT_EQ(a.age, 0.0);
    }
  }
}

TEST(Exact, RobotNodesGiveTheInProcessCommands) {
  const LoadedScene s = doors({"time.duration=20", "sensing.type=exact"});
  Simulation in_process(s, gibbsflock::testing::registry(), 1);
  gibbsflock::testing::NodesInProcess nodes(s, gibbsflock::testing::registry(), in_process.robot_count());
  Simulation distributed(s, gibbsflock::testing::registry(), SimulationOptions{1, &nodes});
  while (in_process.step_index() < in_process.total_steps()) {
    in_process.step();
    distributed.step();
    ASSERT_EQ(in_process.u_cmd(), distributed.u_cmd()) << "step " << in_process.step_index();
  }
  EXPECT_EQ(nodes.sensing_stats().heard, 0);  // an exact node runs no model
}
