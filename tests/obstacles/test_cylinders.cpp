// cylinders: configuration, the arena defaults of z_min / z_max, and errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gibbsflock/geometry.hpp"
#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;

std::string error_path(const std::string& yaml) {
  try {
    make<ObstacleSource>(yaml);
  } catch (const ConfigError& e) {
    return e.path();
  }
  return "<no error>";
}

const CylinderShape& cyl(const std::shared_ptr<const StaticShape>& s) {
  const auto* c = dynamic_cast<const CylinderShape*>(s.get());
  if (!c) throw std::runtime_error("not a cylinder");
  return *c;
}

TEST(Cylinders, DoorsPillarsSpanTheArenaHeight) {
  auto src = make<ObstacleSource>(
      "{type: cylinders, cylinders: [{center: [8, 1.2], radius: 0.15}, {center: [8, -1.2], radius: 0.15}]}");
  const auto shapes = src->static_shapes();
  ASSERT_EQ(shapes.size(), 2u);
  EXPECT_EQ(cyl(shapes[0]).center_xy(), Eigen::Vector2d(8, 1.2));
  EXPECT_EQ(cyl(shapes[1]).center_xy(), Eigen::Vector2d(8, -1.2));
  for (const auto& s : shapes) {
    EXPECT_EQ(cyl(s).radius(), 0.15);
    EXPECT_EQ(cyl(s).z_min(), 0.0);  // arena floor
    EXPECT_EQ(cyl(s).z_max(), 3.0);  // arena ceiling
  }
  // From the side, above the top cap and at the rim.
  const auto& c = cyl(shapes[0]);
  EXPECT_NEAR((c.closest_point(Vec3(8, 0.8, 1.5)) - Vec3(8, 1.05, 1.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c.closest_point(Vec3(8.1, 1.2, 3.5)) - Vec3(8.1, 1.2, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c.closest_point(Vec3(8.55, 1.2, 3.3)) - Vec3(8.15, 1.2, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(signed_distance(c, Vec3(8.55, 1.2, 3.3)), 0.5, 1e-12);
  const auto j = nlohmann::json::parse(src->describe());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["shape"], "cylinder");
  EXPECT_DOUBLE_EQ(j[0]["z_max"].get<double>(), 3.0);
}

TEST(Cylinders, HeightDefaultsFollowTheArenaAndExplicitValuesWin) {
  SceneInfo scene = testing::default_scene();
  scene.arena_min = Vec3(0, 0, 0.5);
  scene.arena_max = Vec3(10, 10, 4);
  auto src = make<ObstacleSource>(
      "{type: cylinders, cylinders: [{center: [1, 1], radius: 0.2}, {center: [2, 2], radius: 0.3, z_min: 1, z_max: 2},"
      " {center: [3, 3], radius: 0.1, z_max: 0.75}, {center: [4, 4], radius: 0.1, z_min: 0}]}",
      scene);
  const auto s = src->static_shapes();
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(cyl(s[0]).z_min(), 0.5);
  EXPECT_EQ(cyl(s[0]).z_max(), 4.0);
  EXPECT_EQ(cyl(s[1]).z_min(), 1.0);
  EXPECT_EQ(cyl(s[1]).z_max(), 2.0);
  EXPECT_EQ(cyl(s[2]).z_min(), 0.5);
  EXPECT_EQ(cyl(s[2]).z_max(), 0.75);
  EXPECT_EQ(cyl(s[3]).z_min(), 0.5);  // below the floor: clipped to the arena
  EXPECT_EQ(cyl(s[3]).z_max(), 4.0);
  EXPECT_FALSE(cyl(s[1]).contains(Vec3(2, 2, 2.5)));
  EXPECT_TRUE(cyl(s[1]).contains(Vec3(2, 2, 1.5)));
}

TEST(Cylinders, ConfigErrors) {
  EXPECT_EQ(error_path("{type: cylinders, cylinders: [{center: [1, 1], radius: 0}]}"), "test.cylinders[0].radius");
  EXPECT_EQ(error_path("{type: cylinders, cylinders: [{center: [1, 1]}]}"), "test.cylinders[0].radius");
  EXPECT_EQ(error_path("{type: cylinders, cylinders: [{radius: 0.1}]}"), "test.cylinders[0].center");
  EXPECT_EQ(error_path("{type: cylinders, cylinders: [{center: [1, 1, 1], radius: 0.1}]}"), "test.cylinders[0].center");
  EXPECT_EQ(error_path("{type: cylinders, cylinders: [{center: [1, 1], radius: 0.1, z_min: 2, z_max: 1}]}"),
            "test.cylinders[0].z_max");
  EXPECT_EQ(error_path("{type: cylinders, cylinders: [{center: [1, 1], radius: 0.1}, {center: [1, 1], radius: 0.1, z_min: 3}]}"),
            "test.cylinders[1].z_max");  // z_min at the ceiling: empty
  EXPECT_EQ(error_path("{type: cylinders, cylinders: [{center: [1, 1], radius: 0.1, z_max: -1}]}"),
            "test.cylinders[0].z_max");
}

}  // namespace
}  // namespace gibbsflock
