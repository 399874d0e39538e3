// The `noisy` sensing plugin (plugins/sensing/noisy.cpp): noise, delay and
// packet loss as the controller sees them, against the simulator's truth; the
// `sensing:` section without `type:`; doors_noisy's counters and bytes across
// thread counts; and a robot's node running the model as the simulator does.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gibbsflock/run.hpp"
#include "gibbsflock/sensing_model.hpp"
#include "gibbsflock/simulator.hpp"
#include "support/nodes_in_process.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

// Two groups of 9 crossing in open space: every robot has neighbours and sees
// the other group for a while.
std::string scene(const std::string& sensing, int count = 9, const std::string& controller = "apf_heuristic") {
  return R"(name: sensing
seed: 3
time: {dt: 0.05, duration: 20}
arena: {min: [-1, -3, 0], max: [9, 3, 3]}
sensing: )" + sensing + R"(
groups:
  - {name: a, count: )" + std::to_string(count) + R"(, start: [1, 0.9, 1.5], goal: [7, -0.9, 1.5], controller: )" +
         controller + R"(,
     reference: {type: waypoints, speed: 0.3, points: [[1, 0.9, 1.5], [7, -0.9, 1.5]]}}
  - {name: b, count: )" + std::to_string(count) + R"(, start: [7, 0.9, 1.5], goal: [1, -0.9, 1.5], controller: )" +
         controller + R"(,
     reference: {type: waypoints, speed: 0.3, points: [[7, 0.9, 1.5], [1, -0.9, 1.5]]}}
)";
}
LoadedScene load(const std::string& text, SceneOptions o = {}) {
  return load_scene_text(text, "sensing.yaml", kScenes, o, gibbsflock::testing::registry());
}
}  // namespace

TEST(Noisy, ZeroSettingsAreExactAndChangeNothing) {
  const LoadedScene s = load(scene("{position_noise: 0, velocity_noise: 0, delay: 0, packet_loss: 0}"));
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  EXPECT_TRUE(sim.sensing().exact());
  for (int k = 0; k < 40; ++k) sim.step();
  sim.sense();
  for (int i = 0; i < sim.robot_count(); ++i) {
    const auto c = sim.clique(i);
    ASSERT_EQ(c.size(), sim.neighbours(i).size() + 1);
    for (size_t m = 1; m < c.size(); ++m) {
      EXPECT_EQ(c[m].state.p, sim.states()[static_cast<size_t>(c[m].id)].p);
      EXPECT_EQ(c[m].age, 0.0);
    }
  }
}

TEST(Noisy, PositionAndVelocityNoiseHaveTheDeclaredSigma) {
  const double sp = 0.04, sv = 0.02;
  const LoadedScene s = load(scene("{position_noise: 0.04, velocity_noise: 0.02}"));
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  double sum_p = 0, sum_p2 = 0, sum_v2 = 0, sum_obs2 = 0;
  int64_t n = 0, n_obs = 0;
  for (int k = 0; k < 500; ++k) {  // the groups cross at t ~ 10 s
    sim.sense();
    for (int i = 0; i < sim.robot_count(); ++i) {
      const auto c = sim.clique(i);
      EXPECT_EQ(c[0].state.p, sim.states()[static_cast<size_t>(i)].p);  // a robot knows itself exactly
      for (size_t m = 1; m < c.size(); ++m) {
        const RobotState& truth = sim.states()[static_cast<size_t>(c[m].id)];
        const Vec3 e = c[m].state.p - truth.p;
        sum_p += e.sum();
        sum_p2 += e.squaredNorm();
        sum_v2 += (c[m].state.v - truth.v).squaredNorm();
        n += 3;
      }
      // Other-group robots as beta-points: the same noise, matched to the nearest true robot.
      for (const BetaPoint& b : sim.perceived(i)) {
        if (!b.dynamic) continue;
        double best = INFINITY;
        for (int j = 0; j < sim.robot_count(); ++j)
          if (sim.robot_group()[static_cast<size_t>(j)] != sim.robot_group()[static_cast<size_t>(i)])
            best = std::min(best, (sim.states()[static_cast<size_t>(j)].p - b.p).squaredNorm());
        sum_obs2 += best;
        n_obs += 3;
      }
    }
    sim.step();
  }
  ASSERT_GT(n, 3000);
  ASSERT_GT(n_obs, 300);
  EXPECT_NEAR(sum_p / n, 0.0, 4 * sp / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum_p2 / n), sp, 0.05 * sp);
  EXPECT_NEAR(std::sqrt(sum_v2 / n), sv, 0.05 * sv);
  EXPECT_NEAR(std::sqrt(sum_obs2 / n_obs), sp, 0.15 * sp);  // nearest-match biases this slightly low
}

TEST(Noisy, DelayShowsTheStateOfDelayStepsAgo) {
  const LoadedScene s = load(scene("{delay: 0.1, extrapolate: false}"));
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  std::vector<std::vector<RobotState>> past;
  for (int k = 0; k < 30; ++k) {
    past.push_back(sim.states());
    sim.sense();
    for (int i = 0; i < sim.robot_count(); ++i) {
      const auto c = sim.clique(i);
      for (size_t m = 1; m < c.size(); ++m) {
        const size_t j = static_cast<size_t>(c[m].id);
        const RobotState& expect = past[static_cast<size_t>(std::max(0, k - 2))][j];
        EXPECT_EQ(c[m].state.p, expect.p) << "step " << k;
        EXPECT_EQ(c[m].state.v, expect.v) << "step " << k;
        EXPECT_DOUBLE_EQ(c[m].age, 0.1);
      }
    }
    sim.step();
  }
  EXPECT_EQ(sim.sensing_stats().lost, 0);
}

TEST(Noisy, ExtrapolationMovesAHeardStateByItsAge) {
  const LoadedScene s = load(scene("{delay: 0.1}"));  // extrapolate: true is the default
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  std::vector<std::vector<RobotState>> past;
  int64_t checked = 0;
  for (int k = 0; k < 30; ++k) {
    past.push_back(sim.states());
    sim.sense();
    for (int i = 0; i < sim.robot_count(); ++i) {
      const auto c = sim.clique(i);
      for (size_t m = 1; m < c.size(); ++m) {
        const RobotState& then = past[static_cast<size_t>(std::max(0, k - 2))][static_cast<size_t>(c[m].id)];
        EXPECT_NEAR((c[m].state.p - (then.p + 0.1 * then.v)).norm(), 0.0, 1e-12) << "step " << k;
        EXPECT_EQ(c[m].state.v, then.v);
        checked += then.v.norm() > 0.01;
      }
    }
    sim.step();
  }
  EXPECT_GT(checked, 100);  // the robots were moving, so the check had something to see
}

TEST(Noisy, LostPacketsReuseTheLastStateWithItsAge) {
  const LoadedScene s = load(scene("{packet_loss: 0.3, max_age: 0.5, extrapolate: false}"));
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  // What each robot last heard of each other robot: (step, state).
  std::map<std::pair<int, int>, std::pair<int64_t, RobotState>> last;
  int64_t held = 0;
  for (int k = 0; k < 300; ++k) {
    sim.sense();
    for (int i = 0; i < sim.robot_count(); ++i) {
      const auto c = sim.clique(i);
      for (size_t m = 1; m < c.size(); ++m) {
        const int j = c[m].id;
        if (c[m].age == 0.0) {
          EXPECT_EQ(c[m].state.p, sim.states()[static_cast<size_t>(j)].p);
          last[{i, j}] = {k, c[m].state};
        } else {
          ++held;
          auto it = last.find({i, j});
          ASSERT_NE(it, last.end()) << "held a state never heard";
          EXPECT_EQ(c[m].state.p, it->second.second.p);
          EXPECT_NEAR(c[m].age, (k - it->second.first) * 0.05, 1e-12);
          EXPECT_LE(c[m].age, 0.5 + 1e-9);
        }
      }
    }
    sim.step();
  }
  const SensingStats st = sim.sensing_stats();
  const double rate = static_cast<double>(st.lost) / static_cast<double>(st.heard + st.lost);
  EXPECT_NEAR(rate, 0.3, 0.02);
  EXPECT_GT(held, 1000);
  EXPECT_EQ(st.lost, st.held + st.dropped);
  EXPECT_GT(st.dropped, 0);  // a robot entering range with its first packet lost is not seen
  EXPECT_LE(st.max_age, 0.5 + 1e-9);
}

TEST(Noisy, NoisyRunsAreIdenticalAcrossThreadsAndDifferAcrossSeeds) {
  const std::string text = scene("{position_noise: 0.02, velocity_noise: 0.01, delay: 0.05, packet_loss: 0.1}", 16);
  auto run = [&](int threads, int seed, const std::string& tag) {
    SceneOptions o;
    o.seed = seed;
    const LoadedScene s = load(text, o);
    RunOptions opts;
    opts.out_dir = gibbsflock::testing::temp_dir(tag);
    opts.threads = threads;
    opts.force = true;
    run_scene(s, gibbsflock::testing::registry(), opts);
    return gibbsflock::testing::read_file(opts.out_dir + "/trajectory.csv");
  };
  const std::string one = run(1, 3, "noisy_t1"), two = run(2, 3, "noisy_t2"), other = run(1, 4, "noisy_s4");
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, two);
  EXPECT_NE(one, other);
}

TEST(Noisy, MetricsReportTheSettingsAndCounters) {
  const LoadedScene s = load(scene("{position_noise: 0.01, delay: 0.05, packet_loss: 0.2}"));
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  for (int k = 0; k < 100; ++k) sim.step();
  sim.finish();
  const std::string j = to_json(sim.metrics().result(sim, 1.0));
  for (const char* key : {"\"sensing\": {", "\"states_lost\"", "\"states_held\"", "\"mean_age\"", "\"max_age_seen\"", "\"loss_rate\""})
    EXPECT_NE(j.find(key), std::string::npos) << key;
  const LoadedScene exact = load(scene("{}"));
  Simulation sim2(exact, gibbsflock::testing::registry(), 1);
  sim2.step();
  sim2.finish();
  EXPECT_EQ(to_json(sim2.metrics().result(sim2, 1.0)).find("\"sensing\": {"), std::string::npos);
}

TEST(Noisy, DelayOffTheStepGridIsAnError) {
  try {
    load(scene("{delay: 0.07}"));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "sensing.delay");
    EXPECT_NE(std::string(e.what()).find("multiple of time.dt"), std::string::npos) << e.what();
    EXPECT_GT(e.loc().line, 0);
  }
  EXPECT_THROW(load(scene("{packet_loss: 1.0}")), ConfigError);
  EXPECT_THROW(load(scene("{position_noise: -0.1}")), ConfigError);
}

TEST(Noisy, NoiseDegradesTheControllerGracefully) {
  // The GRF controller with mild noise: still no collision on this crossing,
  // but a different trajectory (the noise reaches the controller).
  SceneOptions o;
  const LoadedScene clean = load(scene("{}", 4, "grf_heuristic"));
  const LoadedScene noisy = load(scene("{position_noise: 0.01, velocity_noise: 0.01, delay: 0.05, packet_loss: 0.05}", 4,
                                       "grf_heuristic"));
  Simulation a(clean, gibbsflock::testing::registry(), 1), b(noisy, gibbsflock::testing::registry(), 1);
  for (int k = 0; k < 400; ++k) {
    a.step();
    b.step();
  }
  a.finish();
  b.finish();
  const std::string jb = to_json(b.metrics().result(b, 1.0));
  EXPECT_NE(a.states()[0].p, b.states()[0].p);
  EXPECT_NE(jb.find("\"collision_events\": 0"), std::string::npos) << jb;
}

namespace {
// metrics.json without its wall-clock figures (what scripts/identity.py compares).
nlohmann::json deterministic(nlohmann::json m) {
  m.erase("timing");
  m.erase("transport");
  if (m.contains("groups"))
    for (auto& [name, g] : m["groups"].items()) g.erase("reference_build_seconds");
  return m;
}

struct RunFiles {
  std::string trajectory;
  nlohmann::json metrics;
};

RunFiles run_doors_noisy(int threads, const std::vector<std::string>& sets, const std::string& tag) {
  SceneOptions o;
  for (const auto& s : sets) o.overrides.push_back(parse_override(s));
  const LoadedScene s = load_scene(kScenes + "/doors_noisy.yaml", o, gibbsflock::testing::registry());
  RunOptions opts;
  opts.out_dir = gibbsflock::testing::temp_dir(tag);
  opts.threads = threads;
  run_scene(s, gibbsflock::testing::registry(), opts);
  return {gibbsflock::testing::read_file(opts.out_dir + "/trajectory.csv"),
          deterministic(nlohmann::json::parse(gibbsflock::testing::read_file(opts.out_dir + "/metrics.json")))};
}
}  // namespace

TEST(Noisy, DeclaresTheOptionsOfTheSensingSection) {
  const PluginInfo* info = gibbsflock::testing::registry().find("sensing", "noisy");
  ASSERT_NE(info, nullptr);
  std::vector<std::string> names;
  for (const ParamSpec& p : info->parameters) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"position_noise", "velocity_noise", "delay", "packet_loss", "max_age",
                                             "obstacle_noise", "extrapolate"}));
  // Every default is exact: a bare `type: noisy` is the paper's setting.
  auto model = gibbsflock::testing::make<SensingModel>("{type: noisy}");
  EXPECT_TRUE(model->exact());
  EXPECT_FALSE(gibbsflock::testing::make<SensingModel>("{type: noisy, packet_loss: 0.1}")->exact());
  EXPECT_FALSE(gibbsflock::testing::make<SensingModel>("{type: noisy, delay: 0.05}")->exact());
  EXPECT_TRUE(gibbsflock::testing::make<SensingModel>("{type: noisy, max_age: 2, extrapolate: true}")->exact());
}

TEST(Noisy, ASectionWithoutTypeIsTheNoisyModelWithItsOptions) {
  const std::string opts = "position_noise: 0.02, velocity_noise: 0.01, delay: 0.05, packet_loss: 0.1";
  const LoadedScene typeless = load(scene("{" + opts + "}", 4));
  const LoadedScene named = load(scene("{type: noisy, " + opts + "}", 4));
  EXPECT_EQ(typeless.params.get_plugin("sensing").type, "noisy");
  EXPECT_EQ(typeless.params.get_section("sensing").get_double("packet_loss"), 0.1);  // the old section reader still works
  const std::string config = effective_config_yaml(typeless);
  EXPECT_NE(config.find("type: noisy"), std::string::npos) << config;
  EXPECT_NE(config.find("max_age: 0.5"), std::string::npos) << config;  // every default written out, as before
  Simulation a(typeless, gibbsflock::testing::registry(), 1), b(named, gibbsflock::testing::registry(), 1);
  for (int k = 0; k < 100; ++k) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.states()[0].p, b.states()[0].p);
  EXPECT_EQ(a.sensing_stats().lost, b.sensing_stats().lost);
  EXPECT_FALSE(a.sensing_model().exact());
  // `sensing:` with nothing under it: the noisy model at its defaults, i.e. exact.
  EXPECT_TRUE(Simulation(load(scene("")), gibbsflock::testing::registry(), 1).sensing_model().exact());
}

TEST(Noisy, UnknownOrMisplacedKeysAreErrors) {
  for (const char* bad : {"{position_nosie: 0.01}", "{type: noisy, position_nosie: 0.01}"}) {
    try {
      load(scene(bad));
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), "sensing.position_nosie") << e.what();
      EXPECT_NE(std::string(e.what()).find("did you mean 'position_noise'"), std::string::npos) << e.what();
    }
  }
  // A noise option under another model is not silently dropped.
  EXPECT_THROW(load(scene("{type: exact, position_noise: 0.01}")), ConfigError);
  try {
    load(scene("{type: noisey}"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("Did you mean 'noisy'?"), std::string::npos) << e.what();
  }
  // The model's own checks are errors of loading the scene, at their key.
  try {
    load(scene("{delay: 0.2, packet_loss: 0.1, max_age: 0.1}"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.path(), "sensing.max_age") << e.what();
  }
}

TEST(Noisy, DoorsNoisyCountersAndBytesAreTheSameWithOneAndTwoThreads) {
  // The counters of main 572a223 (before sensing became a plugin), seed 1: the
  // same seeded counter-based streams give the same run, with the states as
  // heard and no age margin (the defaults before delay-robustness).
  const std::vector<std::string> before = {"sensing.extrapolate=false", "groups.*.controller.safety_filter.age_margin=false"};
  const RunFiles one = run_doors_noisy(1, before, "doors_noisy_t1"), two = run_doors_noisy(2, before, "doors_noisy_t2");
  ASSERT_FALSE(one.trajectory.empty());
  EXPECT_EQ(one.trajectory, two.trajectory);
  EXPECT_EQ(one.metrics, two.metrics);
  const auto& st = one.metrics["sensing"];
  EXPECT_EQ(st["states_heard"].get<int64_t>(), 29862);
  EXPECT_EQ(st["states_lost"].get<int64_t>(), 1572);
  EXPECT_EQ(st["states_held"].get<int64_t>(), 1568);
  EXPECT_EQ(st["states_dropped"].get<int64_t>(), 4);
  EXPECT_EQ(st["max_age_seen"].get<double>(), 0.2);
  EXPECT_NEAR(st["loss_rate"].get<double>(), 0.05, 0.005);
  EXPECT_EQ(st["position_noise"].get<double>(), 0.01);
  EXPECT_EQ(st["delay"].get<double>(), 0.05);
  EXPECT_EQ(one.metrics["collision_events"].get<int64_t>(), 0);
  // 16 robots: above the parallel threshold, so two threads really perceive in parallel.
  std::vector<std::string> sixteen = before;
  sixteen.push_back("groups.*.count=8");
  const RunFiles a = run_doors_noisy(1, sixteen, "doors_noisy16_t1"), b = run_doors_noisy(2, sixteen, "doors_noisy16_t2");
  ASSERT_GE(16, Simulation::parallel_threshold());
  EXPECT_EQ(a.trajectory, b.trajectory);
  EXPECT_EQ(a.metrics, b.metrics);
  EXPECT_EQ(a.metrics["sensing"]["states_heard"].get<int64_t>(), 87902);
  EXPECT_EQ(a.metrics["sensing"]["states_lost"].get<int64_t>(), 4546);
  EXPECT_EQ(a.metrics["sensing"]["states_held"].get<int64_t>(), 4530);
  EXPECT_EQ(a.metrics["sensing"]["states_dropped"].get<int64_t>(), 16);
  // The defaults (extrapolated, age margin) are as reproducible, and differ.
  const RunFiles d1 = run_doors_noisy(1, {}, "doors_noisy_d1"), d2 = run_doors_noisy(2, {}, "doors_noisy_d2");
  EXPECT_EQ(d1.trajectory, d2.trajectory);
  EXPECT_EQ(d1.metrics, d2.metrics);
  EXPECT_NE(d1.trajectory, one.trajectory);
  EXPECT_TRUE(d1.metrics["sensing"]["extrapolate"].get<bool>());
}

TEST(Noisy, RobotNodesRunTheModelAndGiveTheInProcessCommands) {
  // Every robot through its own RobotNode (its own model object, serving its
  // group) against the in-process step, step by step over all of doors_noisy.
  // Also 8 robots per group with 30 % loss: neighbourhoods change and held
  // states matter, so a node must keep the views of its whole group.
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{}, std::vector<std::string>{"sensing.extrapolate=true", "sensing.delay=0.1"},
        std::vector<std::string>{"groups.*.count=8", "sensing.packet_loss=0.3", "time.duration=40"}}) {
    SceneOptions o;
    for (const auto& s : sets) o.overrides.push_back(parse_override(s));
    const LoadedScene s = load_scene(kScenes + "/doors_noisy.yaml", o, gibbsflock::testing::registry());
    Simulation in_process(s, gibbsflock::testing::registry(), 1);
    gibbsflock::testing::NodesInProcess nodes(s, gibbsflock::testing::registry(), in_process.robot_count());
    Simulation distributed(s, gibbsflock::testing::registry(), SimulationOptions{1, &nodes});
    while (in_process.step_index() < in_process.total_steps()) {
      const int64_t k = in_process.step_index();
      in_process.step();
      distributed.step();
      ASSERT_EQ(in_process.u_cmd(), distributed.u_cmd()) << "step " << k;
      for (size_t i = 0; i < in_process.states().size(); ++i) {
        ASSERT_EQ(in_process.states()[i].p, distributed.states()[i].p) << "step " << k << ", robot " << i;
        ASSERT_EQ(in_process.states()[i].v, distributed.states()[i].v) << "step " << k << ", robot " << i;
        ASSERT_EQ(in_process.reports()[i].candidates, distributed.reports()[i].candidates);
      }
    }
    // Each node heard for its own robot exactly what the simulator's model heard for it.
    const SensingStats a = in_process.sensing_stats(), b = nodes.sensing_stats();
    EXPECT_GT(a.lost, 0);
    EXPECT_EQ(a.heard, b.heard);
    EXPECT_EQ(a.lost, b.lost);
    EXPECT_EQ(a.held, b.held);
    EXPECT_EQ(a.dropped, b.dropped);
    EXPECT_EQ(a.sum_age, b.sum_age);
  }
}

TEST(Noisy, ARobotNodeRecordsTheStepsItSkippedAndRefusesGoingBack) {
  // A realtime node that fell behind answers step 4 after step 0: the model must
  // still have steps 1-3 (here: the delay of 2 steps reads step 2). They are
  // recorded with the states the node has, so it answers as a node that was
  // given those states at every step (apf_heuristic keeps nothing between steps;
  // no packet loss: a view keeps nothing either). A moving sphere beside purple/0
  // checks that the step asked for perceives the obstacles of its own time.
  SceneOptions o;
  for (const char* set : {"groups.*.controller=apf_heuristic", "sensing.delay=0.1", "sensing.packet_loss=0",
                          "obstacles.moving_spheres.spheres=[{radius: 0.15, speed: 0.1, waypoints: [[0.4, -1.8, 1.2], "
                          "[0.4, 1.5, 1.2]]}]"})
    o.overrides.push_back(parse_override(set));
  const LoadedScene s = load_scene(kScenes + "/doors_noisy.yaml", o, gibbsflock::testing::registry());
  RobotNode skipping(s, gibbsflock::testing::registry(), 0), every(s, gibbsflock::testing::registry(), 0);
  const size_t n = static_cast<size_t>(skipping.robot_count());
  const std::vector<RobotState> s0 = skipping.scene().start_states();
  std::vector<RobotState> s4 = s0;
  for (size_t j = 0; j < n; ++j) s4[j].p += Vec3(0.01 * static_cast<double>(j), 0.005, 0.0);
  const std::vector<Vec3> u_prev(n, Vec3::Zero());
  const std::vector<uint8_t> known(n, 1);
  auto heard = [&](const std::vector<RobotState>& x) {
    return HeardStates{x, u_prev, skipping.scene().robot_group(), known, {}};
  };
  ControlReport r;
  EXPECT_EQ(skipping.compute(0, heard(s0), r), every.compute(0, heard(s0), r));
  for (int64_t k = 1; k < 4; ++k) every.compute(k, heard(s4), r);
  const Vec3 u = skipping.compute(4, heard(s4), r);
  EXPECT_EQ(u, every.compute(4, heard(s4), r));
  EXPECT_THROW(skipping.compute(4, heard(s4), r), RunError);
  EXPECT_THROW(skipping.compute(2, heard(s4), r), RunError);
}
