// Shared clique work (grf_predictive share_cliques): every step's
// controls are bit-identical to the unshared computation, work is actually
// reused when perception is exact, and never otherwise.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/simulator.hpp"
#include "support/plugin_test.hpp"

using namespace gibbsflock;

namespace {
const std::string kScenes = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios";

// Four groups of four at spacing 0.3 m (diagonal 0.42 m < r_s): each group is
// one clique, so half of the work repeats, and 16 robots run on the worker pool.
const char* kTightGroups = R"(name: tight_groups
arena: {min: [0, -12, 0], max: [16, 12, 3]}
time: {duration: 20}
groups:
  - {name: g0, count: 4, start: [2, -8, 1], goal: [8, -8, 1], spacing: 0.3, jitter: 0.01, controller: grf_heuristic,
     reference: {type: waypoints, speed: 0.2, points: [[2, -8, 1], [8, -8, 1]]}}
  - {name: g1, count: 4, start: [2, -3, 1], goal: [8, -3, 1], spacing: 0.3, jitter: 0.01, controller: grf_heuristic,
     reference: {type: waypoints, speed: 0.2, points: [[2, -3, 1], [8, -3, 1]]}}
  - {name: g2, count: 4, start: [2, 2, 1], goal: [8, 2, 1], spacing: 0.3, jitter: 0.01, controller: grf_heuristic,
     reference: {type: waypoints, speed: 0.2, points: [[2, 2, 1], [8, 2, 1]]}}
  - {name: g3, count: 4, start: [2, 7, 1], goal: [8, 7, 1], spacing: 0.3, jitter: 0.01, controller: grf_heuristic,
     reference: {type: waypoints, speed: 0.2, points: [[2, 7, 1], [8, 7, 1]]}}
)";

LoadedScene scene(const std::string& file, const std::string& preset, bool share, std::vector<std::string> sets) {
  SceneOptions o;
  o.controller = preset;
  sets.push_back(std::string("groups.*.controller.share_cliques=") + (share ? "true" : "false"));
  for (const std::string& s : sets) o.overrides.push_back(parse_override(s));
  if (file == "tight_groups")
    return load_scene_text(kTightGroups, "tight_groups.yaml", kScenes, o, gibbsflock::testing::registry());
  return load_scene(kScenes + "/" + file, o, gibbsflock::testing::registry());
}

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0; }

struct Case {
  std::string file, preset;
  std::vector<std::string> sets;
  int threads = 1;
};

// Flies the scene twice in lockstep, shared and unshared, and compares every
// command and state bit for bit. Returns the shared run's metrics.
RunMetrics expect_identical(const Case& c) {
  const LoadedScene on = scene(c.file, c.preset, true, c.sets), off = scene(c.file, c.preset, false, c.sets);
  Simulation a(on, gibbsflock::testing::registry(), c.threads), b(off, gibbsflock::testing::registry(), c.threads);
  int64_t first_difference = -1;
  while (a.step_index() < a.total_steps() && first_difference < 0) {
    a.step();
    b.step();
    for (int i = 0; i < a.robot_count(); ++i)
      if (!same_bits(a.u_cmd()[i], b.u_cmd()[i]) || !same_bits(a.states()[i].p, b.states()[i].p) ||
          !same_bits(a.states()[i].v, b.states()[i].v)) {
        first_difference = a.step_index();
        ADD_FAILURE() << c.file << " " << c.preset << ": robot " << i << " differs at step " << a.step_index()
                      << ": u " << a.u_cmd()[i].transpose() << " vs " << b.u_cmd()[i].transpose();
        break;
      }
  }
  a.finish();
  b.finish();
  const RunMetrics ma = a.metrics().result(a, 0.0), mb = b.metrics().result(b, 0.0);
  EXPECT_EQ(ma.controller_stats.energy_evaluations_per_robot_step,
            mb.controller_stats.energy_evaluations_per_robot_step);
  EXPECT_EQ(mb.controller_stats.reused_evaluation_share, 0.0);
  return ma;
}

double reuse(const RunMetrics& m) { return m.controller_stats.reused_evaluation_share; }
}  // namespace

TEST(SharedCliques, DoorsIdenticalToUnshared) {
  // The shipped preset: safety filter with the uniform fallback, so robot i's
  // own block is sometimes its own (filtered) and sometimes the shared one.
  for (const char* seed : {"seed=1", "seed=2"}) {
    const RunMetrics m = expect_identical({"doors.yaml", "grf_heuristic", {seed}});
    EXPECT_GT(reuse(m), 0.3) << seed;  // the groups of four are mostly one clique
  }
}

TEST(SharedCliques, EveryVariantIdenticalToUnshared) {
  // The paper's controller (no filter), the braking fallback, neighbours
  // holding their input, and the uniform grid (45x dearer, so 20 s only).
  EXPECT_GT(reuse(expect_identical({"doors.yaml", "grf_paper", {}})), 0.3);
  EXPECT_GT(reuse(expect_identical({"doors.yaml", "grf_heuristic", {"groups.*.controller.safety_filter.fallback=braking"}})),
            0.3);
  // With held inputs a member's block is one candidate, and robot i's own
  // block is the only large one: little is left to share (1.4 % on doors).
  EXPECT_GT(reuse(expect_identical({"doors.yaml", "grf_heuristic", {"groups.*.controller.neighbor_model=current_input"}})),
            0.005);
  // The start lattice (spacing r_f < r_s < sqrt(2) r_f) gives every member a
  // different neighbour set in each clique; sharing starts once the flock
  // closes up (0 over the first 10 s, 8 % over 20 s).
  EXPECT_GT(reuse(expect_identical({"doors.yaml", "grf_uniform", {"time.duration=20"}})), 0.05);
  // Every pair of a clique coupled (coupling whole_clique): pair matrices beyond r_s are shared too.
  EXPECT_GT(reuse(expect_identical({"doors.yaml", "grf_paper", {"groups.*.controller.coupling=whole_clique"}})), 0.3);
}

TEST(SharedCliques, ThreadsIdenticalToUnshared) {
  // 16 robots: above the parallel threshold, so two (three) workers claim the
  // same blocks at once; and the lattice of scale, where sharing switches off.
  // (6.8 % reused: the safety filter often gives each robot its own block.)
  EXPECT_GT(reuse(expect_identical({"tight_groups", "", {}, 2})), 0.03);
  EXPECT_GT(reuse(expect_identical({"tight_groups", "", {}, 3})), 0.03);
  expect_identical({"scale.yaml", "", {"groups.flock.count=64", "time.duration=8"}, 2});
}

TEST(SharedCliques, NothingSharedUnderImperfectSensing) {
  // doors_noisy: each robot hears its neighbours differently, so no two
  // cliques may share; the run equals the unshared one and reuses nothing.
  const RunMetrics m = expect_identical({"doors_noisy.yaml", "", {"time.duration=20"}});
  EXPECT_EQ(reuse(m), 0.0);
}
