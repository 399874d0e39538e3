// ompl reference (planners/): the path is collision-free at 1 cm sampling with
// the clearance, crosses each wall inside the tagged opening's rectangle, is
// byte-identical for the same seed (in one process and across processes), the
// errors name the opening, and the time parameterisation has constant speed and
// total length equal to the path length.
#include <gtest/gtest.h>

#include <Eigen/Geometry>  // cross(): no longer reached through FCL

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/static_world.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

const char* kDoors =
    "{type: door_walls, thickness: 0.1, height: 2.5, walls: ["
    "{x: 5, openings: [{tag: purple, y: -1.5, z: 1.2, width: 1.0, height: 1.0},"
    "                  {tag: orange, y: 1.5, z: 1.2, width: 1.0, height: 1.0}]},"
    "{x: 11, openings: [{tag: purple, y: 1.5, z: 1.2, width: 1.0, height: 1.0},"
    "                   {tag: orange, y: -1.5, z: 1.2, width: 1.0, height: 1.0}]}]}";
const char* kPillars = "{type: cylinders, cylinders: [{center: [8, 1.2], radius: 0.15}, {center: [8, -1.2], radius: 0.15}]}";

// The example reference.
const char* kPurple = "{type: ompl, via: [purple], speed: 0.25, planner: RRTstar, time_limit: 1.0, clearance: 0.3}";

std::unique_ptr<StaticWorld> make_world(const std::vector<std::string>& sources) {
  std::vector<std::shared_ptr<const StaticShape>> shapes;
  std::vector<Opening> openings;
  for (const auto& y : sources) {
    auto src = gibbsflock::testing::make<ObstacleSource>(y);
    for (auto& s : src->static_shapes()) shapes.push_back(s);
    for (auto& o : src->openings()) openings.push_back(o);
  }
  return std::make_unique<StaticWorld>(shapes, openings, Vec3(0, -3, 0), Vec3(16, 3, 3));
}

std::unique_ptr<StaticWorld> doors_world() { return make_world({kDoors, kPillars}); }

// The doors scene's context for a group (start and goal from scenarios/doors.yaml).
SceneInfo group_scene(const World& world, const std::string& group, uint64_t seed = 1) {
  SceneInfo s = gibbsflock::testing::default_scene();
  s.scene_name = "doors";
  s.seed = seed;
  s.world = &world;
  s.group = group;
  s.group_count = 4;
  if (group == "orange") {
    s.group_index = 1;
    s.start = Vec3(15, -1.5, 1.2);
    s.goal = Vec3(1, 1.5, 1.2);
  } else {
    s.group_index = 0;
    s.start = Vec3(1, -1.5, 1.2);
    s.goal = Vec3(15, 1.5, 1.2);
  }
  return s;
}

std::vector<Opening> tagged(const World& w, const std::string& tag) {
  std::vector<Opening> out;
  for (const Opening& o : w.openings())
    if (o.tag == tag) out.push_back(o);
  return out;
}

// Every 1 cm of arc length (the reference moves at `speed`), and the end point.
void expect_collision_free(const Reference& ref, const World& w, double speed, double clearance) {
  const double T = ref.end_time();
  ASSERT_TRUE(std::isfinite(T));
  const double dt = 0.01 / speed;
  double worst = std::numeric_limits<double>::infinity();
  int samples = 0;
  for (int64_t k = 0;; ++k) {
    const double t = std::min(T, static_cast<double>(k) * dt);
    const Vec3 p = ref.sample(t).p;
    worst = std::min(worst, w.clearance(p));
    EXPECT_TRUE((p.array() >= w.arena_min().array()).all() && (p.array() <= w.arena_max().array()).all())
        << "left the arena at t = " << t << ": " << p.transpose();
    ++samples;
    if (t >= T) break;
  }
  EXPECT_GE(worst, clearance - 1e-6) << "closest approach to an obstacle over " << samples << " samples";
  EXPECT_GT(samples, 500);
}

// The path crosses the plane of the opening's wall exactly once, inside the
// opening's rectangle shrunk by the clearance.
void expect_crosses_inside(const Reference& ref, const Opening& o, double speed, double clearance) {
  const Vec3 n = o.normal.normalized(), wa = o.width_axis.normalized(), up = n.cross(wa);
  const double dt = 0.005 / speed;
  int crossings = 0;
  Vec3 prev = ref.sample(0.0).p;
  for (double t = dt; t <= ref.end_time() + dt; t += dt) {
    const Vec3 p = ref.sample(t).p;
    const double a = n.dot(prev - o.center), b = n.dot(p - o.center);
    if ((a < 0.0) != (b < 0.0)) {
      const Vec3 q = prev + (a / (a - b)) * (p - prev);
      ++crossings;
      EXPECT_LE(std::abs(wa.dot(q - o.center)), 0.5 * o.width - clearance + 1e-6) << q.transpose();
      EXPECT_LE(std::abs(up.dot(q - o.center)), 0.5 * o.height - clearance + 1e-6) << q.transpose();
    }
    prev = p;
  }
  EXPECT_EQ(crossings, 1) << "through opening '" << o.tag << "' at " << o.center.transpose();
}

std::vector<std::pair<double, ReferenceSample>> table(const Reference& r) { return r.tabulate(0.05, r.end_time() + 1.0); }

bool same_bytes(const std::vector<std::pair<double, ReferenceSample>>& a,
                const std::vector<std::pair<double, ReferenceSample>>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (std::memcmp(&a[k].first, &b[k].first, sizeof(double)) != 0) return false;
    if (std::memcmp(a[k].second.p.data(), b[k].second.p.data(), 3 * sizeof(double)) != 0) return false;
    if (std::memcmp(a[k].second.v.data(), b[k].second.v.data(), 3 * sizeof(double)) != 0) return false;
  }
  return true;
}

// The ConfigError of a configuration that must fail ("<no error>" if it does not).
std::string error_of(const std::string& yaml, const SceneInfo& scene, std::string* path = nullptr) {
  try {
    gibbsflock::testing::make<Reference>(yaml, scene);
  } catch (const ConfigError& e) {
    if (path) *path = e.path();
    return e.bare_message();
  }
  return "<no error>";
}

TEST(OmplReference, DoorsPathIsCollisionFreeAndCrossesTheTaggedOpenings) {
  auto w = doors_world();
  for (const std::string group : {"purple", "orange"}) {
    SCOPED_TRACE(group);
    const std::string yaml =
        "{type: ompl, via: [" + group + "], speed: 0.25, planner: RRTstar, time_limit: 1.0, clearance: 0.3}";
    auto ref = gibbsflock::testing::make<Reference>(yaml, group_scene(*w, group));
    expect_collision_free(*ref, *w, 0.25, 0.3);
    const auto ops = tagged(*w, group);
    ASSERT_EQ(ops.size(), 2u);
    for (const Opening& o : ops) expect_crosses_inside(*ref, o, 0.25, 0.3);
    // Starts at the start, ends and holds at the goal; about as long as the hand-placed 15 m path.
    const SceneInfo s = group_scene(*w, group);
    EXPECT_EQ(ref->sample(0.0).p, s.start);
    EXPECT_EQ(ref->sample(ref->end_time()).p, s.goal);
    EXPECT_GT(0.25 * ref->end_time(), 14.0);
    EXPECT_LT(0.25 * ref->end_time(), 16.0);
  }
}

// In the doors scene every leg simplifies to its straight segment, whatever the
// seed; the planners' raw paths (simplify and smooth off) are where seeds show.
const char* kRaw = ", simplify: false, smooth: false}";

TEST(OmplReference, EveryPlannerGivesAValidDeterministicPath) {
  auto w = doors_world();
  for (const char* planner : {"RRTstar", "InformedRRTstar", "BITstar", "PRMstar"}) {
    for (const bool raw : {false, true}) {
      SCOPED_TRACE(std::string(planner) + (raw ? " raw" : " post-processed"));
      const std::string yaml =
          std::string("{type: ompl, via: [purple], planner: ") + planner + ", time_limit: 5" + (raw ? kRaw : "}");
      auto a = gibbsflock::testing::make<Reference>(yaml, group_scene(*w, "purple", 7));
      // Automatic clearance: robot radius 0.12 + 0.1 m.
      expect_collision_free(*a, *w, 0.25, 0.22);
      for (const Opening& o : tagged(*w, "purple")) expect_crosses_inside(*a, o, 0.25, 0.22);
      auto b = gibbsflock::testing::make<Reference>(yaml, group_scene(*w, "purple", 7));
      EXPECT_TRUE(same_bytes(table(*a), table(*b)));
      // BIT* and PRM* (whose roadmap holds both ends) take the straight legs at once: only the
      // RRT* family's raw paths vary with the seed.
      if (raw && std::string(planner).find("RRTstar") != std::string::npos) {
        auto c = gibbsflock::testing::make<Reference>(yaml, group_scene(*w, "purple", 8));
        EXPECT_FALSE(same_bytes(table(*a), table(*c)));
      }
    }
  }
}

TEST(OmplReference, SameSeedSameBytesEvenAfterOtherPlanning) {
  auto w = doors_world();
  for (const std::string& yaml : {std::string(kPurple), "{type: ompl, via: [purple]" + std::string(kRaw)}) {
    SCOPED_TRACE(yaml);
    auto first = gibbsflock::testing::make<Reference>(yaml, group_scene(*w, "purple", 3));
    const auto t1 = table(*first);
    // Other OMPL use in between (another seed, another group, another planner).
    auto other = gibbsflock::testing::make<Reference>(yaml, group_scene(*w, "purple", 4));
    gibbsflock::testing::make<Reference>("{type: ompl, via: [orange], planner: PRMstar}", group_scene(*w, "orange", 3));
    auto again = gibbsflock::testing::make<Reference>(yaml, group_scene(*w, "purple", 3));
    EXPECT_EQ(first->end_time(), again->end_time());
    EXPECT_TRUE(same_bytes(t1, table(*again)));
    if (yaml != kPurple) {
      EXPECT_FALSE(same_bytes(t1, table(*other)));  // the seed matters: the test is not vacuous
    }
  }
}

TEST(OmplReference, SameSeedSameFileAcrossProcesses) {
  const std::string scene = std::string(GIBBSFLOCK_SOURCE_DIR) + "/scenarios/doors_ompl.yaml";
  const std::string raw = " --set groups.*.reference.simplify=false groups.*.reference.smooth=false";
  const std::string dir = gibbsflock::testing::temp_dir("ompl_plan");
  std::string out;
  for (const char* run : {"a", "b"}) {
    ASSERT_EQ(gibbsflock::testing::run_cli("plan " + scene + " --out " + dir + "/" + run + " --no-figures", &out), 0)
        << out;
    ASSERT_EQ(gibbsflock::testing::run_cli("plan " + scene + raw + " --out " + dir + "/raw_" + run + " --no-figures", &out), 0)
        << out;
  }
  ASSERT_EQ(gibbsflock::testing::run_cli("plan " + scene + raw + " --seed 2 --out " + dir + "/raw_seed2 --no-figures", &out), 0)
      << out;
  auto read = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  for (const char* g : {"purple", "orange"}) {
    for (const std::string& kind : {std::string(), std::string("raw_")}) {
      const std::string a = read(dir + "/" + kind + "a/reference_" + g + ".csv");
      EXPECT_GT(a.size(), 1000u) << kind << g;
      EXPECT_EQ(a, read(dir + "/" + kind + "b/reference_" + g + ".csv")) << kind << g;
    }
    EXPECT_NE(read(dir + "/raw_a/reference_" + g + ".csv"), read(dir + "/raw_seed2/reference_" + g + ".csv")) << g;
  }
}

TEST(OmplReference, ConstantSpeedAndTotalLengthEqualToThePathLength) {
  auto w = doors_world();
  for (const char* smooth : {"true", "false"}) {
    SCOPED_TRACE(smooth);
    const double speed = 0.2;
    auto ref = gibbsflock::testing::make<Reference>(
        std::string("{type: ompl, via: [purple], speed: 0.2, clearance: 0.3, smooth: ") + smooth + "}",
        group_scene(*w, "purple"));
    const double T = ref->end_time();
    // Arc length measured independently: chords at 0.5 mm.
    const double dt = 0.0005 / speed;
    double length = 0.0;
    Vec3 prev = ref->sample(0.0).p;
    for (int64_t k = 1;; ++k) {
      const double t = std::min(T, static_cast<double>(k) * dt);
      const ReferenceSample s = ref->sample(t);
      length += (s.p - prev).norm();
      prev = s.p;
      if (t < T) {
        EXPECT_NEAR(s.v.norm(), speed, 1e-12) << t;
      }
      if (t >= T) break;
    }
    EXPECT_NEAR(length, speed * T, 1e-4);
    // p is the integral of v: over any 0.5 s, away from the end.
    for (double t = 0.0; t + 0.5 < T; t += 3.7) {
      Vec3 integral = Vec3::Zero();
      for (int k = 0; k < 500; ++k) integral += ref->sample(t + (k + 0.5) * 0.001).v * 0.001;
      EXPECT_NEAR((ref->sample(t + 0.5).p - ref->sample(t).p - integral).norm(), 0.0, 2e-4) << t;
    }
    // Holds at the goal with zero velocity; before t = 0, at the start at rest.
    for (double t : {T, T + 0.05, T + 100.0, 1e9}) {
      EXPECT_EQ(ref->sample(t).p, Vec3(15, 1.5, 1.2));
      EXPECT_EQ(ref->sample(t).v, Vec3::Zero());
    }
    EXPECT_EQ(ref->sample(-1.0).p, Vec3(1, -1.5, 1.2));
    EXPECT_EQ(ref->sample(-1.0).v, Vec3::Zero());
  }
}

TEST(OmplReference, PathPassesThroughTheOpeningCentres) {
  // Straight along the normal within half the approach distance of each centre, smoothed or not.
  auto w = doors_world();
  for (const char* smooth : {"false", "true"}) {
    SCOPED_TRACE(smooth);
    auto ref = gibbsflock::testing::make<Reference>(std::string("{type: ompl, via: [purple], smooth: ") + smooth + "}",
                                                    group_scene(*w, "purple"));
    for (const Opening& o : tagged(*w, "purple")) {
      double best = 1e9, off_axis = 0.0;
      for (double t = 0; t <= ref->end_time(); t += 0.001) {
        const Vec3 p = ref->sample(t).p;
        best = std::min(best, (p - o.center).norm());
        const Vec3 d = p - o.center;
        if (std::abs(d.dot(o.normal)) <= 0.5) off_axis = std::max(off_axis, (d - d.dot(o.normal) * o.normal).norm());
      }
      EXPECT_LT(best, 0.25 * 0.001 + 1e-9) << o.center.transpose();
      EXPECT_LT(off_axis, 1e-9) << o.center.transpose();
    }
  }
}

TEST(OmplReference, OpeningsInListedOrderOrAlongTheWay) {
  // Two openings with their own tags; `along` passes them by position, `listed` as written.
  auto w = make_world({"{type: door_walls, walls: [{x: 5, openings: [{tag: a, y: 0, z: 1.2}]},"
                       " {x: 11, openings: [{tag: b, y: 0, z: 1.2}]}]}"});
  SceneInfo s = group_scene(*w, "purple");
  s.start = Vec3(1, 0, 1.2);
  s.goal = Vec3(8, 0, 1.2);  // between the walls: b must be passed and come back
  auto time_at = [](const Reference& r, const Vec3& c) {
    double best = 1e9, when = -1;
    for (double t = 0; t <= r.end_time(); t += 0.01) {
      const double d = (r.sample(t).p - c).norm();
      if (d < best) best = d, when = t;
    }
    return when;
  };
  auto along = gibbsflock::testing::make<Reference>("{type: ompl, via: [b, a], smooth: false, time_limit: 5}", s);
  EXPECT_LT(time_at(*along, Vec3(5, 0, 1.2)), time_at(*along, Vec3(11, 0, 1.2)));
  expect_collision_free(*along, *w, 0.25, 0.22);
  s.goal = Vec3(1, 1, 1.2);  // back home: b first, as listed, then a on the way back
  auto listed = gibbsflock::testing::make<Reference>(
      "{type: ompl, via: [b, a], order: listed, smooth: false, time_limit: 5}", s);
  EXPECT_LT(time_at(*listed, Vec3(11, 0, 1.2)), time_at(*listed, Vec3(5, 0, 1.2)));
  expect_collision_free(*listed, *w, 0.25, 0.22);
}

TEST(OmplReference, AutomaticClearanceIsCappedByTheNarrowestOpening) {
  // A 0.4 m opening admits 0.2 m, less than the automatic 0.22 m: the path still gets through.
  auto w = make_world({"{type: door_walls, walls: [{x: 5, openings: [{tag: slot, y: 0, z: 1.2, width: 0.4}]}]}"});
  SceneInfo s = group_scene(*w, "purple");
  s.start = Vec3(1, 0, 1.2);
  s.goal = Vec3(9, 0.5, 1.2);
  auto ref = gibbsflock::testing::make<Reference>("{type: ompl, via: [slot]}", s);
  expect_collision_free(*ref, *w, 0.25, 0.2);
  expect_crosses_inside(*ref, w->openings()[0], 0.25, 0.2);
}

TEST(OmplReference, TooLargeClearanceNamesTheOpeningItCloses) {
  auto w = doors_world();
  std::string path;
  const std::string msg = error_of("{type: ompl, via: [purple], clearance: 0.6}", group_scene(*w, "purple"), &path);
  EXPECT_NE(msg.find("closes opening 'purple' at (5, -1.5, 1.2)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("admits at most 0.5 m"), std::string::npos) << msg;
  EXPECT_NE(path.find("clearance"), std::string::npos) << path;
  // Exactly half the opening is allowed (the passage is the centre line).
  auto ref = gibbsflock::testing::make<Reference>("{type: ompl, via: [purple], clearance: 0.5}", group_scene(*w, "purple"));
  expect_collision_free(*ref, *w, 0.25, 0.5);
}

TEST(OmplReference, ImpossibleOpeningsGiveTheNamedError) {
  // An opening narrower than twice the clearance.
  auto narrow = make_world({"{type: door_walls, walls: [{x: 5, openings: [{tag: purple, y: -1.5, z: 1.2, width: 0.5}]}]}"});
  SceneInfo s = group_scene(*narrow, "purple");
  s.goal = Vec3(9, 0, 1.2);
  std::string msg = error_of("{type: ompl, via: [purple], clearance: 0.3}", s);
  EXPECT_NE(msg.find("opening 'purple' at (5, -1.5, 1.2)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("admits at most 0.25 m"), std::string::npos) << msg;
  // Too small for the robot at all (automatic clearance).
  auto slit = make_world({"{type: door_walls, walls: [{x: 5, openings: [{tag: slit, y: 0, z: 1.2, width: 0.2}]}]}"});
  s = group_scene(*slit, "purple");
  s.start = Vec3(1, 0, 1.2);
  s.goal = Vec3(9, 0, 1.2);
  msg = error_of("{type: ompl, via: [slit]}", s);
  EXPECT_NE(msg.find("opening 'slit' at (5, 0, 1.2)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("too small for a robot of radius 0.12 m"), std::string::npos) << msg;
  // A passable opening from which the goal cannot be reached: the wall at x = 11 has none and
  // reaches the ceiling (the doors scene's 2.5 m walls leave a way over them).
  auto closed = make_world({"{type: door_walls, height: 3.0, walls: [{x: 5, openings: [{tag: purple, y: -1.5, z: 1.2}]},"
                            " {x: 11, openings: []}]}"});
  msg = error_of("{type: ompl, via: [purple], time_limit: 0.3}", group_scene(*closed, "purple"));
  EXPECT_NE(msg.find("no collision-free path from the waypoint after opening 'purple' at (5, -1.5, 1.2) to the goal"),
            std::string::npos)
      << msg;
  // An opening blocked right behind: the straight passage through it is not free.
  auto blocked = make_world({kDoors, "{type: boxes, boxes: [{center: [5.5, -1.5, 1.2], size: [0.2, 0.6, 0.6]}]}"});
  msg = error_of("{type: ompl, via: [purple]}", group_scene(*blocked, "purple"));
  EXPECT_NE(msg.find("no straight passage through opening 'purple' at (5, -1.5, 1.2)"), std::string::npos) << msg;
}

TEST(OmplReference, OtherConfigurationErrors) {
  auto w = doors_world();
  const SceneInfo s = group_scene(*w, "purple");
  std::string path;
  std::string msg = error_of("{type: ompl, via: [purple, green]}", s, &path);
  EXPECT_NE(msg.find("no opening is tagged 'green'; the scene's openings are tagged 'purple', 'orange'"),
            std::string::npos)
      << msg;
  EXPECT_NE(path.find("via"), std::string::npos) << path;
  msg = error_of("{type: ompl, via: [purple], speed: 0.35}", s);
  EXPECT_NE(msg.find("exceeds robot.v_max"), std::string::npos) << msg;
  msg = error_of("{type: ompl, via: [purple], clearance: 0.1}", s);
  EXPECT_NE(msg.find("below robot.radius"), std::string::npos) << msg;
  msg = error_of("{type: ompl, via: [purple], approach: 5.5}", s);  // 5.5 m before x = 5 is outside the arena
  EXPECT_NE(msg.find("before opening 'purple' at (5, -1.5, 1.2)"), std::string::npos) << msg;
  msg = error_of("{type: ompl, via: [purple, purple]}", s);
  EXPECT_NE(msg.find("listed twice"), std::string::npos) << msg;
  EXPECT_NE(error_of("{type: ompl, via: [purple], planner: RRTConnect}", s).find("RRTstar"), std::string::npos);
}

}  // namespace
}  // namespace gibbsflock
