// door_walls: the frame decomposition of the doors scene (docs/algorithm.md), the
// openings it reports, and every configuration error.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/static_world.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;

const char* kDoors =
    "{type: door_walls, thickness: 0.1, height: 2.5, walls: ["
    "{x: 5, openings: [{tag: purple, y: -1.5, z: 1.2, width: 1.0, height: 1.0},"
    "                  {tag: orange, y: 1.5, z: 1.2, width: 1.0, height: 1.0}]},"
    "{x: 11, openings: [{tag: purple, y: 1.5, z: 1.2, width: 1.0, height: 1.0},"
    "                   {tag: orange, y: -1.5, z: 1.2, width: 1.0, height: 1.0}]}]}";

struct BoxSpec {
  Vec3 center, size;
};

std::vector<BoxSpec> boxes_of(const ObstacleSource& src) {
  std::vector<BoxSpec> out;
  for (const auto& s : src.static_shapes()) {
    const auto* b = dynamic_cast<const BoxShape*>(s.get());
    EXPECT_TRUE(b) << "not a box: " << s->describe();
    if (!b) continue;
    EXPECT_EQ(b->yaw(), 0.0);
    out.push_back({b->center(), b->size()});
  }
  return out;
}

bool has_box(const std::vector<BoxSpec>& boxes, const Vec3& c, const Vec3& sz) {
  return std::any_of(boxes.begin(), boxes.end(), [&](const BoxSpec& b) {
    return (b.center - c).norm() < 1e-12 && (b.size - sz).norm() < 1e-12;
  });
}

// The error path of a configuration that must fail.
std::string error_path(const std::string& yaml, const SceneInfo& scene = testing::default_scene()) {
  try {
    make<ObstacleSource>(yaml, scene);
  } catch (const ConfigError& e) {
    return e.path();
  }
  return "<no error>";
}

TEST(DoorWalls, DoorsSceneHasSevenFrameBoxesPerWall) {
  auto src = make<ObstacleSource>(kDoors);
  const auto boxes = boxes_of(*src);
  ASSERT_EQ(boxes.size(), 14u);
  EXPECT_EQ(src->dynamic_count(), 0);
  for (double x : {5.0, 11.0}) {
    EXPECT_EQ(std::count_if(boxes.begin(), boxes.end(), [&](const BoxSpec& b) { return b.center.x() == x; }), 7)
        << "wall x = " << x;
    // Full-height boxes between and beside the openings (y in [-3,-2], [-1,1], [2,3]).
    EXPECT_TRUE(has_box(boxes, Vec3(x, -2.5, 1.25), Vec3(0.1, 1, 2.5)));
    EXPECT_TRUE(has_box(boxes, Vec3(x, 0, 1.25), Vec3(0.1, 2, 2.5)));
    EXPECT_TRUE(has_box(boxes, Vec3(x, 2.5, 1.25), Vec3(0.1, 1, 2.5)));
    // Below (z in [0, 0.7]) and above (z in [1.7, 2.5]) each opening.
    for (double y : {-1.5, 1.5}) {
      EXPECT_TRUE(has_box(boxes, Vec3(x, y, 0.35), Vec3(0.1, 1, 0.7)));
      EXPECT_TRUE(has_box(boxes, Vec3(x, y, 2.1), Vec3(0.1, 1, 0.8)));
    }
  }
}

TEST(DoorWalls, BoxesCoverTheWallExceptTheOpenings) {
  auto src = make<ObstacleSource>(kDoors);
  const auto shapes = src->static_shapes();
  int solid = 0, open = 0;
  for (double x : {5.0, 11.0}) {
    for (double y = -2.975; y < 3; y += 0.05) {
      for (double z = 0.025; z < 2.5; z += 0.05) {
        const Vec3 p(x + 0.03, y, z);
        const int inside = static_cast<int>(
            std::count_if(shapes.begin(), shapes.end(), [&](const auto& s) { return s->contains(p); }));
        const bool in_opening = z > 0.7 && z < 1.7 && std::abs(std::abs(y) - 1.5) < 0.5;
        EXPECT_EQ(inside, in_opening ? 0 : 1) << p.transpose();
        (in_opening ? open : solid)++;
      }
    }
  }
  EXPECT_EQ(open, 2 * 2 * 20 * 20);
  EXPECT_GT(solid, 0);
  // Above the wall and beside it: free.
  for (const auto& s : shapes) {
    EXPECT_FALSE(s->contains(Vec3(5, 0, 2.6)));
    EXPECT_FALSE(s->contains(Vec3(5.06, 0, 1.0)));
  }
}

TEST(DoorWalls, OpeningsAreReported) {
  auto src = make<ObstacleSource>(kDoors);
  const auto ops = src->openings();
  ASSERT_EQ(ops.size(), 4u);
  struct Want {
    const char* tag;
    Vec3 c;
  } want[] = {{"purple", Vec3(5, -1.5, 1.2)}, {"orange", Vec3(5, 1.5, 1.2)},
              {"purple", Vec3(11, 1.5, 1.2)}, {"orange", Vec3(11, -1.5, 1.2)}};
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(ops[k].tag, want[k].tag);
    EXPECT_NEAR((ops[k].center - want[k].c).norm(), 0.0, 1e-15);
    EXPECT_EQ(ops[k].normal, Vec3::UnitX());
    EXPECT_EQ(ops[k].width_axis, Vec3::UnitY());
    EXPECT_DOUBLE_EQ(ops[k].width, 1.0);
    EXPECT_DOUBLE_EQ(ops[k].height, 1.0);
    EXPECT_DOUBLE_EQ(ops[k].wall_thickness, 0.1);
  }
}

TEST(DoorWalls, RobotInTheCentreOfAnOpeningSeesTheFourFrameBoxes) {
  auto src = make<ObstacleSource>(kDoors);
  const StaticWorld world(src->static_shapes(), src->openings(), Vec3(0, -3, 0), Vec3(16, 3, 3));
  std::vector<BetaPoint> pts;
  const Vec3 p(5, -1.5, 1.2);
  world.static_points(p, 0.6, pts);
  ASSERT_EQ(pts.size(), 4u);
  const Vec3 want[] = {Vec3(5, -2, 1.2), Vec3(5, -1, 1.2), Vec3(5, -1.5, 0.7), Vec3(5, -1.5, 1.7)};
  for (const Vec3& w : want) {
    const bool found = std::any_of(pts.begin(), pts.end(), [&](const BetaPoint& b) { return (b.p - w).norm() < 1e-12; });
    EXPECT_TRUE(found) << w.transpose();
  }
  for (const BetaPoint& b : pts) EXPECT_NEAR((b.p - p).norm(), 0.5, 1e-12);
  EXPECT_NEAR(world.clearance(p), 0.5, 1e-12);
  // With the paper's sensing radius (0.4631 < 0.5) the centre of an opening sees nothing.
  pts.clear();
  world.static_points(p, 0.4631, pts);
  EXPECT_TRUE(pts.empty());
}

TEST(DoorWalls, DescribeIsAJsonArrayOfTheBoxes) {
  auto src = make<ObstacleSource>(kDoors);
  const auto j = nlohmann::json::parse(src->describe());
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 14u);
  for (const auto& b : j) {
    EXPECT_EQ(b["shape"], "box");
    EXPECT_EQ(b["center"].size(), 3u);
    EXPECT_EQ(b["size"].size(), 3u);
  }
}

TEST(DoorWalls, OpeningsAtTheEdgesLeaveNoEmptyBoxes) {
  // Opening touching the arena's y edge and the floor: only the box above it and one full box remain.
  auto src = make<ObstacleSource>("{type: door_walls, walls: [{x: 8, openings: [{tag: a, y: -2.5, z: 0.5}]}]}");
  const auto boxes = boxes_of(*src);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_TRUE(has_box(boxes, Vec3(8, -2.5, 1.75), Vec3(0.1, 1, 1.5)));
  EXPECT_TRUE(has_box(boxes, Vec3(8, 0.5, 1.25), Vec3(0.1, 5, 2.5)));
  // Two adjacent openings (touching at y = 0) share the split.
  auto adj = make<ObstacleSource>(
      "{type: door_walls, walls: [{x: 8, openings: [{tag: a, y: 0.5, z: 1.2}, {tag: a, y: -0.5, z: 1.2}]}]}");
  EXPECT_EQ(boxes_of(*adj).size(), 6u);  // 2 full + 2 x (below, above)
  EXPECT_EQ(adj->openings().size(), 2u);  // duplicate tags on one wall are fine
}

TEST(DoorWalls, WallWithoutOpeningsIsOneBoxAndFollowsTheArena) {
  SceneInfo scene = testing::default_scene();
  scene.arena_min = Vec3(-1, -2, 1);
  scene.arena_max = Vec3(4, 1, 5);
  auto src = make<ObstacleSource>("{type: door_walls, thickness: 0.2, height: 3, walls: [{x: 2}]}", scene);
  const auto boxes = boxes_of(*src);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_TRUE(has_box(boxes, Vec3(2, -0.5, 2.5), Vec3(0.2, 3, 3)));  // z from the floor (1) to 1 + 3
  EXPECT_TRUE(src->openings().empty());
}

TEST(DoorWalls, ConfigErrors) {
  // Opening outside its wall along y (y + w/2 = 3.3 > 3).
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 5, openings: [{tag: a, y: 2.8, z: 1.2}]}]}"),
            "test.walls[0].openings[0].y");
  // Opening outside its wall along z (z + h/2 = 2.8 > 2.5), on the second wall.
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 5}, {x: 6, openings: [{tag: a, y: 0, z: 2.3}]}]}"),
            "test.walls[1].openings[0].z");
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 5, openings: [{tag: a, y: 0, z: 0.4}]}]}"),
            "test.walls[0].openings[0].z");
  // Two overlapping openings (y ranges [-0.5, 0.5] and [0, 1]).
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 5, openings: [{tag: a, y: 0, z: 1}, {tag: b, y: 0.5, z: 2}]}]}"),
            "test.walls[0].openings[1].y");
  // A wall outside the arena (x in [0, 16] with its thickness).
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 17}]}"), "test.walls[0].x");
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 5}, {x: 0.02}]}"), "test.walls[1].x");
  // Walls taller than the arena.
  EXPECT_EQ(error_path("{type: door_walls, height: 3.5, walls: [{x: 5}]}"), "test.height");
  // Declaration checks done by the validator.
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 5, openings: [{y: 0, z: 1}]}]}"),
            "test.walls[0].openings[0].tag");
  EXPECT_EQ(error_path("{type: door_walls, walls: [{openings: []}]}"), "test.walls[0].x");
  EXPECT_EQ(error_path("{type: door_walls, thickness: 0, walls: [{x: 5}]}"), "test.thickness");
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 5, openings: [{tag: a, y: 0, z: 1, width: -1}]}]}"),
            "test.walls[0].openings[0].width");
  EXPECT_EQ(error_path("{type: door_walls}"), "test.walls");
  // The doors scene itself is valid, and so is a wall at the arena's edge.
  EXPECT_EQ(error_path(kDoors), "<no error>");
  EXPECT_EQ(error_path("{type: door_walls, walls: [{x: 0.05}, {x: 15.95}]}"), "<no error>");
}

}  // namespace
}  // namespace gibbsflock
