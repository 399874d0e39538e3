// Imperfect sensing and communication: noise, delay and packet loss as the
// controller sees them, against the simulator's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gibbsflock/run.hpp"
#include "gibbsflock/simulator.hpp"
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

TEST(Sensing, ZeroSettingsAreExactAndChangeNothing) {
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

TEST(Sensing, PositionAndVelocityNoiseHaveTheDeclaredSigma) {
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

TEST(Sensing, DelayShowsTheStateOfDelayStepsAgo) {
  const LoadedScene s = load(scene("{delay: 0.1}"));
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

TEST(Sensing, ExtrapolationMovesAHeardStateByItsAge) {
  const LoadedScene s = load(scene("{delay: 0.1, extrapolate: true}"));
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

TEST(Sensing, LostPacketsReuseTheLastStateWithItsAge) {
  const LoadedScene s = load(scene("{packet_loss: 0.3, max_age: 0.5}"));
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

TEST(Sensing, NoisyRunsAreIdenticalAcrossThreadsAndDifferAcrossSeeds) {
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

TEST(Sensing, MetricsReportTheSettingsAndCounters) {
  const LoadedScene s = load(scene("{position_noise: 0.01, delay: 0.05, packet_loss: 0.2}"));
  Simulation sim(s, gibbsflock::testing::registry(), 1);
  for (int k = 0; k < 100; ++k) sim.step();
  sim.finish();
  const std::string j = sim.metrics_json(1.0);
  for (const char* key : {"\"sensing\": {", "\"states_lost\"", "\"states_held\"", "\"mean_age\"", "\"max_age_seen\"", "\"loss_rate\""})
    EXPECT_NE(j.find(key), std::string::npos) << key;
  const LoadedScene exact = load(scene("{}"));
  Simulation sim2(exact, gibbsflock::testing::registry(), 1);
  sim2.step();
  sim2.finish();
  EXPECT_EQ(sim2.metrics_json(1.0).find("\"sensing\": {"), std::string::npos);
}

TEST(Sensing, DelayOffTheStepGridIsAnError) {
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

TEST(Sensing, NoiseDegradesTheControllerGracefully) {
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
  const std::string ja = a.metrics_json(1.0), jb = b.metrics_json(1.0);
  EXPECT_NE(a.states()[0].p, b.states()[0].p);
  EXPECT_NE(jb.find("\"collision_events\": 0"), std::string::npos) << jb;
}
