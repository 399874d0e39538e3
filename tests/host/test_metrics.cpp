// The metrics by value: hand-built trajectories and perceptions fed to the
// MetricsAccumulator, every figure checked against a value computed by hand
// (docs/results.md gives the definitions).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/scene_runtime.hpp"
#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {

const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

// One group `a` of `count` robots whose reference moves along +x at 0.2 m/s
// from (1, 0, 1) to (9, 0, 1) (40 s), goal (9, 0, 1); dt = 0.1 s; r_c = 0.12 m.
std::string scene_text(int count, const std::string& extra_groups = "") {
  return "name: metrics\nseed: 1\ntime: {dt: 0.1, duration: 2.0}\narena: {min: [-5, -5, 0], max: [15, 5, 3]}\n"
         "groups:\n  - {name: a, count: " +
         std::to_string(count) +
         ", start: [1, 0, 1], spacing: 0.4, jitter: 0, goal: [9, 0, 1],\n"
         "     reference: {type: waypoints, speed: 0.2, points: [[1, 0, 1], [9, 0, 1]]}, controller: apf_heuristic}\n" +
         extra_groups;
}

// States and perception of one sample, written by a test's trajectory.
struct Sample {
  std::vector<RobotState> x;
  Perception truth;
};

// Feeds `steps` steps of a hand-made trajectory to a MetricsAccumulator over the
// scene's runtime. `at(k, t, sample)` writes the state and perception at step k;
// `u(k, i)` robot i's commanded input, `applied(k, i)` what the plant applied
// (default: the commanded input).
class Driver {
 public:
  explicit Driver(const std::string& text)
      : scene_(load_scene_text(text, "metrics.yaml", kScenes, {}, gibbsflock::testing::registry())),
        sim_(scene_, gibbsflock::testing::registry(), 1),
        acc_(sim_.scene()) {}

  const GroupRuntime& group(size_t g) const { return sim_.scene().groups()[g]; }
  double dt() const { return sim_.dt(); }

  RunMetrics run(int steps, const std::function<void(int, double, Sample&)>& at,
                 const std::function<Vec3(int, int)>& u = [](int, int) { return Vec3::Zero(); },
                 const std::function<Vec3(int, int)>& applied = nullptr) {
    const size_t n = static_cast<size_t>(sim_.robot_count());
    Sample before = blank(n), after = blank(n);
    before.truth.t = 0.0;
    at(0, 0.0, before);
    std::vector<Vec3> uc(n), ua(n);
    std::vector<ControlReport> reports(n);
    std::vector<double> seconds(n, 0.0);
    for (int k = 0; k < steps; ++k) {
      const double t = k * dt();
      after.truth.t = (k + 1) * dt();
      at(k + 1, after.truth.t, after);
      for (size_t i = 0; i < n; ++i) {
        uc[i] = u(k, static_cast<int>(i));
        ua[i] = applied ? applied(k, static_cast<int>(i)) : uc[i];
      }
      StepView v;
      v.step = k;
      v.t = t;
      v.dt = dt();
      v.before = before.x;
      v.after = after.x;
      v.u_cmd = uc;
      v.u_applied = ua;
      v.truth = &before.truth;
      v.reports = reports;
      v.compute_seconds = seconds;
      acc_.on_step(sim_, v);
      std::swap(before, after);
      after = blank(n);
    }
    acc_.on_finish(sim_, before.x, before.truth);
    RunInfo info;
    info.steps = steps;
    info.simulated_time = steps * dt();
    return acc_.result(info, before.x, 0.0);
  }

 private:
  static Sample blank(size_t n) {
    Sample s;
    s.x.assign(n, RobotState{});
    s.truth.neighbours.assign(n, {});
    s.truth.obstacles.assign(n, {});
    s.truth.others.assign(n, {});
    s.truth.clearance.assign(n, kNever);
    return s;
  }

  LoadedScene scene_;
  Simulation sim_;
  MetricsAccumulator acc_;
};

BetaPoint dynamic_point(const Vec3& p, double radius) {
  BetaPoint b;
  b.p = p;
  b.dynamic = true;
  b.radius = radius;
  return b;
}

}  // namespace

// A robot flying its reference's line 0.3 m to the side, at the reference's
// velocity: r_dev = 0.3 exactly, the path length is the reference's 0.2 m/s x 2 s,
// and a constant input (0.3, 0.4, 0) gives u_avg = 0.5.
TEST(Metrics, StraightLineAtAKnownOffset) {
  Driver d(scene_text(1));
  const Reference& ref = *d.group(0).reference;
  const RunMetrics m = d.run(
      20,
      [&](int, double t, Sample& s) {
        const ReferenceSample r = ref.sample(t);
        s.x[0].p = r.p + Vec3(0, 0.3, 0);
        s.x[0].v = r.v;
      },
      [](int, int) { return Vec3(0.3, 0.4, 0.0); });
  const GroupResult& g = m.groups.at(0);
  EXPECT_NEAR(g.r_dev, 0.3, 1e-12);
  EXPECT_NEAR(g.r_dev_centroid, 0.3, 1e-12);
  EXPECT_NEAR(g.L_avg, 0.4, 1e-12);
  EXPECT_NEAR(m.robots.at(0).L, 0.4, 1e-12);
  EXPECT_NEAR(g.u_avg, 0.5, 1e-12);
  EXPECT_NEAR(g.u_avg_applied, 0.5, 1e-12);
  EXPECT_NEAR(m.overall.r_dev, 0.3, 1e-12);
  EXPECT_FALSE(g.steady_nn_distance.has_value());  // a group of one has no neighbour
  EXPECT_FALSE(g.time_to_goal.has_value());
  EXPECT_FALSE(m.success);  // 8 m from its goal at the end
  EXPECT_EQ(m.collision_events, 0);
}

// Commanded and applied inputs are averaged separately: u_cmd alternates
// |u| = 0.4 and 0 (mean 0.2), the plant applied (0, 0.1, 0) throughout (0.1).
TEST(Metrics, CommandedAndAppliedInputsAreSeparate) {
  Driver d(scene_text(1));
  const RunMetrics m = d.run(
      10, [&](int, double, Sample& s) { s.x[0].p = Vec3(1, 0, 1); },
      [](int k, int) { return k % 2 ? Vec3::Zero() : Vec3(0, 0, 0.4); },
      [](int, int) { return Vec3(0, 0.1, 0); });
  EXPECT_NEAR(m.groups.at(0).u_avg, 0.2, 1e-12);
  EXPECT_NEAR(m.groups.at(0).u_avg_applied, 0.1, 1e-12);
  EXPECT_NEAR(m.robots.at(0).u_avg_applied, 0.1, 1e-12);
  EXPECT_NEAR(m.overall.u_avg_applied, 0.1, 1e-12);
  EXPECT_NEAR(m.groups.at(0).L_avg, 0.0, 1e-15);
}

// A robot on a circle of radius R = 0.5 around a reference held at its start
// point: r_dev = R; the path of N chords of angle 2 pi / N is 2 N R sin(pi / N).
TEST(Metrics, CircleAroundAFixedReferencePoint) {
  const std::string text = "name: metrics\nseed: 1\ntime: {dt: 0.1, duration: 2.0}\n"
                           "arena: {min: [-5, -5, 0], max: [15, 5, 3]}\ngroups:\n"
                           "  - {name: a, count: 1, start: [1, 0, 1], jitter: 0, goal: [1, 0, 1],\n"
                           "     reference: {type: waypoints, speed: 0.2, points: [[1, 0, 1]]}, controller: apf_heuristic}\n";
  Driver d(text);
  const int N = 40;
  const double R = 0.5;
  const RunMetrics m = d.run(N, [&](int k, double, Sample& s) {
    const double a = 2.0 * M_PI * k / N;
    s.x[0].p = Vec3(1 + R * std::cos(a), R * std::sin(a), 1);
  });
  const GroupResult& g = m.groups.at(0);
  EXPECT_NEAR(g.r_dev, R, 1e-12);
  EXPECT_NEAR(g.r_dev_centroid, R, 1e-12);  // one robot: its own centroid
  EXPECT_NEAR(g.L_avg, 2.0 * N * R * std::sin(M_PI / N), 1e-12);
  // It ends where it started, 0.5 m from the goal: within robot_tolerance (0.75)
  // but not centroid_tolerance (0.3).
  EXPECT_NEAR(g.final_centroid_goal_distance, R, 1e-12);
  EXPECT_FALSE(g.at_goal);
}

// Two robots of one group approach at 0.05 m per step from 0.6 m apart, hold
// 0.2 m (below 2 r_c = 0.24) for steps 8..12, then part again. Every sample
// (steps 0..20, the final state included) is read.
TEST(Metrics, RobotRobotApproachAndOneCollisionOfKSteps) {
  Driver d(scene_text(2));
  auto gap = [](int k) { return k < 8 ? 0.6 - 0.05 * k : (k <= 12 ? 0.2 : 0.2 + 0.05 * (k - 12)); };
  const RunMetrics m = d.run(20, [&](int k, double, Sample& s) {
    s.x[0].p = Vec3(5, 0, 1);
    s.x[1].p = Vec3(5 + gap(k), 0, 1);
    s.truth.neighbours[0] = {1};
    s.truth.neighbours[1] = {0};
  });
  // Samples at or below 0.24: k = 8..12 (0.6 - 0.05*7 = 0.25 is above) -> 5 samples, each robot.
  const RuleResult& inter = m.collisions[kInterRobot];
  EXPECT_EQ(inter.robot_steps, 2 * 5);
  EXPECT_EQ(inter.events, 2);  // one onset per robot
  EXPECT_NEAR(inter.min_distance, 0.2, 1e-12);
  EXPECT_NEAR(*inter.threshold, 0.24, 1e-15);
  EXPECT_NEAR(m.groups.at(0).r_inter_min, 0.2, 1e-12);
  EXPECT_NEAR(m.robots.at(1).r_inter_min, 0.2, 1e-12);
  EXPECT_NEAR(m.robots.at(1).r_min, 0.2, 1e-12);
  EXPECT_EQ(m.collision_events, 2);
  EXPECT_FALSE(m.success);
}

// Two separate contacts are two events per robot; a contact touching exactly
// 2 r_c counts (the rule is "at or below").
TEST(Metrics, SeparateContactsAreSeparateEvents) {
  Driver d(scene_text(2));
  const double rc2 = 2 * 0.12;
  auto gap = [&](int k) { return (k == 3 || k == 4 || k == 9) ? rc2 : 0.5; };
  const RunMetrics m = d.run(12, [&](int k, double, Sample& s) {
    s.x[0].p = Vec3(5, 0, 1);
    s.x[1].p = Vec3(5, gap(k), 1);
    s.truth.neighbours[0] = {1};
    s.truth.neighbours[1] = {0};
  });
  EXPECT_EQ(m.collisions[kInterRobot].robot_steps, 2 * 3);
  EXPECT_EQ(m.collisions[kInterRobot].events, 2 * 2);
}

// A robot flies toward a wall: the host's clearance falls 0.5, 0.4, ... and
// stays at 0.1 (below r_c = 0.12) for 4 samples; r_static_min is the least.
TEST(Metrics, RobotWallApproach) {
  Driver d(scene_text(1));
  const RunMetrics m = d.run(10, [&](int k, double, Sample& s) {
    s.x[0].p = Vec3(5, 0, 1);
    s.truth.clearance[0] = k < 4 ? 0.5 - 0.1 * k : (k < 8 ? 0.1 : 0.3);
  });
  const RuleResult& stat = m.collisions[kStatic];
  EXPECT_EQ(stat.robot_steps, 4);  // k = 4..7
  EXPECT_EQ(stat.events, 1);
  EXPECT_NEAR(stat.min_distance, 0.1, 1e-12);
  EXPECT_NEAR(m.groups.at(0).r_static_min, 0.1, 1e-12);
  EXPECT_NEAR(m.overall.r_static_min, 0.1, 1e-12);
  EXPECT_EQ(m.collisions[kInterRobot].events, 0);
}

// A moving sphere of radius 0.2 passes at centre distances 0.5, 0.3, 0.3, 0.5:
// r_dynamic_min is the centre distance 0.3, and the rule (d <= r_c + radius = 0.32)
// is violated for two samples.
TEST(Metrics, MovingObstacleApproach) {
  Driver d(scene_text(1));
  const double dist[] = {0.5, 0.3, 0.3, 0.5, 0.6};
  const RunMetrics m = d.run(4, [&](int k, double, Sample& s) {
    s.x[0].p = Vec3(5, 0, 1);
    s.truth.obstacles[0] = {dynamic_point(Vec3(5, dist[k], 1), 0.2)};
  });
  EXPECT_NEAR(m.groups.at(0).r_dynamic_min, 0.3, 1e-12);
  EXPECT_EQ(m.collisions[kDynamic].robot_steps, 2);
  EXPECT_EQ(m.collisions[kDynamic].events, 1);
  EXPECT_NEAR(m.collisions[kDynamic].min_distance, 0.3, 1e-12);
}

// Leaving the arena is the fourth rule; it has no threshold.
TEST(Metrics, LeavingTheArena) {
  Driver d(scene_text(1));
  const RunMetrics m = d.run(5, [&](int k, double, Sample& s) { s.x[0].p = Vec3(14.5 + 0.2 * k, 0, 1); });
  // x = 14.5, 14.7, 14.9 inside (max 15); 15.1, 15.3, 15.5 outside.
  EXPECT_EQ(m.collisions[kArena].robot_steps, 3);
  EXPECT_EQ(m.collisions[kArena].events, 1);
  EXPECT_FALSE(m.collisions[kArena].threshold.has_value());
}

// The steady-state nearest-neighbour distance averages only the samples where a
// robot has a neighbour, no obstacle in sight and the reference's velocity.
TEST(Metrics, SteadyNearestNeighbourDistance) {
  Driver d(scene_text(2));
  const Reference& ref = *d.group(0).reference;
  // Samples 0..9: 0.5 apart, at the reference velocity. Sample 3: an obstacle in
  // sight (not steady). Sample 6: robot 1 0.1 m/s too fast (not steady for it).
  const RunMetrics m = d.run(9, [&](int k, double t, Sample& s) {
    const ReferenceSample r = ref.sample(t);
    const double gap = 0.5 + 0.01 * k;
    for (int i = 0; i < 2; ++i) {
      s.x[static_cast<size_t>(i)].p = r.p + Vec3(0, i * gap, 0);
      s.x[static_cast<size_t>(i)].v = r.v;
    }
    if (k == 6) s.x[1].v += Vec3(0.1, 0, 0);
    s.truth.neighbours[0] = {1};
    s.truth.neighbours[1] = {0};
    if (k == 3) s.truth.obstacles[0] = s.truth.obstacles[1] = {dynamic_point(Vec3(0, 4, 1), 0.1)};
  });
  // Robot samples counted: 10 samples x 2 robots, minus 2 (k = 3), minus 1 (k = 6, robot 1).
  double sum = 0.0;
  for (int k = 0; k <= 9; ++k) {
    const double gap = 0.5 + 0.01 * k;
    if (k != 3) sum += gap;
    if (k != 3 && k != 6) sum += gap;
  }
  const GroupResult& g = m.groups.at(0);
  EXPECT_EQ(g.steady_samples, 17);
  ASSERT_TRUE(g.steady_nn_distance.has_value());
  EXPECT_NEAR(*g.steady_nn_distance, sum / 17, 1e-12);
}

// Time to goal is the first sample where the centroid is within 0.3 m and every
// robot within 0.75 m of the goal; success needs that at the end and no collision.
TEST(Metrics, TimeToGoalAndSuccess) {
  Driver d(scene_text(2));
  const Vec3 goal = d.group(0).goal;
  // The pair (0.6 m apart, centred on the line) comes in along x at 0.15 m per
  // sample from 1.0 m behind the goal: 1.0, 0.85, 0.7, 0.55, 0.4, 0.25 (k = 5), ...
  const RunMetrics m = d.run(15, [&](int k, double, Sample& s) {
    const double behind = std::max(0.0, 1.0 - 0.15 * k);
    s.x[0].p = goal + Vec3(-behind, -0.3, 0);
    s.x[1].p = goal + Vec3(-behind, 0.3, 0);
  });
  // The centroid is within 0.3 m first at k = 5 (0.25 m); each robot is then
  // sqrt(0.25^2 + 0.3^2) = 0.39 m <= 0.75 m from the goal.
  const GroupResult& g = m.groups.at(0);
  ASSERT_TRUE(g.time_to_goal.has_value());
  EXPECT_NEAR(*g.time_to_goal, 5 * d.dt(), 1e-12);
  EXPECT_TRUE(g.at_goal);
  EXPECT_NEAR(g.final_max_robot_goal_distance, 0.3, 1e-12);
  EXPECT_TRUE(m.success);
}

// One robot out of robot_tolerance at the end fails the rule even with the centroid at the goal.
TEST(Metrics, OneRobotTooFarFailsSuccess) {
  Driver d(scene_text(2));
  const Vec3 goal = d.group(0).goal;
  const RunMetrics m = d.run(3, [&](int, double, Sample& s) {
    s.x[0].p = goal + Vec3(0, -0.8, 0);
    s.x[1].p = goal + Vec3(0, 0.8, 0);
  });
  EXPECT_NEAR(m.groups.at(0).final_centroid_goal_distance, 0.0, 1e-12);
  EXPECT_NEAR(m.groups.at(0).final_max_robot_goal_distance, 0.8, 1e-12);
  EXPECT_FALSE(m.groups.at(0).at_goal);
  EXPECT_FALSE(m.success);
}

// The overall figures average over robots (u, L) and over groups (r_dev).
TEST(Metrics, OverallAveragesRobotsAndGroups) {
  const std::string b = "  - {name: b, count: 1, start: [1, 2, 1], jitter: 0, goal: [9, 2, 1],\n"
                        "     reference: {type: waypoints, speed: 0.2, points: [[1, 2, 1], [9, 2, 1]]}, "
                        "controller: apf_heuristic}\n";
  Driver d(scene_text(2, b));
  const Reference& ra = *d.group(0).reference;
  const Reference& rb = *d.group(1).reference;
  // Group a: both robots 0.1 off their reference, still; group b: 0.4 off, still.
  const RunMetrics m = d.run(
      4,
      [&](int, double, Sample& s) {
        s.x[0].p = ra.sample(0).p + Vec3(0, 0.1, 0);
        s.x[1].p = ra.sample(0).p + Vec3(0, -0.1, 0);
        s.x[2].p = rb.sample(0).p + Vec3(0, 0.4, 0);
      },
      [](int, int i) { return Vec3(0.1 * (i + 1), 0, 0); });
  // r_dev: the reference moves 0.2 m/s, the robots stay: at t the distance is
  // sqrt((0.2 t)^2 + off^2); averaged over samples t = 0, 0.1, ..., 0.4.
  auto mean_dev = [](double off) {
    double s = 0;
    for (int k = 0; k <= 4; ++k) s += std::hypot(0.02 * k, off);
    return s / 5;
  };
  EXPECT_NEAR(m.groups.at(0).r_dev, mean_dev(0.1), 1e-12);
  EXPECT_NEAR(m.groups.at(1).r_dev, mean_dev(0.4), 1e-12);
  EXPECT_NEAR(m.overall.r_dev, (mean_dev(0.1) + mean_dev(0.4)) / 2, 1e-12);
  EXPECT_NEAR(m.overall.u_avg, (0.1 + 0.2 + 0.3) / 3, 1e-12);
  EXPECT_NEAR(m.groups.at(0).u_avg, 0.15, 1e-12);
  // Centroid of group a is on the reference's line: its deviation is the along-track lag only.
  double lag = 0;
  for (int k = 0; k <= 4; ++k) lag += 0.02 * k;
  EXPECT_NEAR(m.groups.at(0).r_dev_centroid, lag / 5, 1e-12);
}

// R_g by hand (spacing s): one robot sits on the centre; 2 = a row at (±s/2, 0); 4 = 2 x 2 at
// (±s/2, ±s/2); 8 = 3 x 3 less a corner, three corners still at (±s, ±s); 36 = 6 x 6, corners at ±2.5 s.
TEST(SuccessRule, LatticeRadiusByHand) {
  const double s = 0.421;
  EXPECT_EQ(lattice_radius(1, s), 0.0);
  EXPECT_NEAR(lattice_radius(2, s), s / 2, 1e-15);
  EXPECT_NEAR(lattice_radius(4, s), s / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(lattice_radius(8, s), std::sqrt(2.0) * s, 1e-15);
  EXPECT_NEAR(lattice_radius(36, s), 2.5 * std::sqrt(2.0) * s, 1e-15);
  EXPECT_EQ(lattice_offset(8, 9, s), Vec3(s, s, 0));  // the ninth robot of a full 3 x 3: a corner
}

// The runtime's start positions (no jitter) are the lattice: the farthest robot from the start is
// R_g away, and the group's tolerance is max(robot_tolerance, R_g + lattice_margin).
TEST(SuccessRule, GroupToleranceFromTheStartLattice) {
  for (int count : {1, 4, 8, 36}) {
    const LoadedScene scene =
        load_scene_text(scene_text(count), "metrics.yaml", kScenes, {}, gibbsflock::testing::registry());
    const Simulation sim(scene, gibbsflock::testing::registry(), 1);
    const GroupRuntime& g = sim.scene().groups().at(0);
    double farthest = 0.0;
    for (const RobotState& x : sim.scene().start_states()) farthest = std::max(farthest, (x.p - g.start).norm());
    EXPECT_NEAR(g.lattice_radius, farthest, 1e-12) << count << " robots";
    EXPECT_NEAR(g.lattice_radius, lattice_radius(count, 0.4), 1e-15) << count << " robots";
    EXPECT_DOUBLE_EQ(g.goal_tolerance, std::max(0.75, g.lattice_radius + 0.3)) << count << " robots";
  }
}

// Every robot comes in on a circle around the goal (the centroid on it) to 0.9 m, 0.1 m per sample
// from 1.4 m. 16 robots (4 x 4 at 0.4 m: R_g = 0.6 sqrt(2) = 0.849 m, tolerance 1.149 m) pass, first
// at 1.1 m (k = 3); a pair (R_g = 0.2 m, so robot_tolerance's 0.75 m) never does. With
// lattice_margin 0 the 16 have 0.849 m and fail at 0.9 m too.
TEST(SuccessRule, RobotAtNinetyCentimetresPassesForALargeGroupOnly) {
  struct Case {
    int count;
    std::string extra;
    double tolerance;
    bool at_goal;
  };
  const double big = 0.6 * std::sqrt(2.0);
  for (const Case& c : {Case{16, "", big + 0.3, true}, Case{2, "", 0.75, false},
                        Case{16, "success: {lattice_margin: 0}\n", big, false}}) {
    Driver d(scene_text(c.count, c.extra));
    const Vec3 goal = d.group(0).goal;
    const RunMetrics m = d.run(8, [&](int k, double, Sample& s) {
      const double r = std::max(0.9, 1.4 - 0.1 * k);
      for (int i = 0; i < c.count; ++i) {
        const double a = 2.0 * M_PI * i / c.count;
        s.x[static_cast<size_t>(i)].p = goal + r * Vec3(std::cos(a), std::sin(a), 0);
      }
    });
    const GroupResult& g = m.groups.at(0);
    const std::string label = std::to_string(c.count) + " robots " + c.extra;
    EXPECT_NEAR(g.goal_tolerance, c.tolerance, 1e-12) << label;
    EXPECT_NEAR(g.final_max_robot_goal_distance, 0.9, 1e-12) << label;
    EXPECT_NEAR(g.final_centroid_goal_distance, 0.0, 1e-12) << label;
    EXPECT_EQ(g.at_goal, c.at_goal) << label;
    EXPECT_EQ(m.success, c.at_goal) << label;
    EXPECT_EQ(g.time_to_goal.has_value(), c.at_goal) << label;
    if (c.at_goal && g.time_to_goal) EXPECT_NEAR(*g.time_to_goal, 3 * d.dt(), 1e-12) << label;
  }
}
