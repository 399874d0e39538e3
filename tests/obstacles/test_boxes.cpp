// boxes: configuration into BoxShapes, rotation, defaults and errors.
#include <gtest/gtest.h>

#include <cmath>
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

TEST(Boxes, BuildsOneShapePerRecord) {
  auto src = make<ObstacleSource>(
      "{type: boxes, boxes: [{center: [2, 1, 0.5], size: [1, 2, 1]}, {center: [6, -1, 1], size: [2, 1, 2], yaw: 0.5}]}");
  const auto shapes = src->static_shapes();
  ASSERT_EQ(shapes.size(), 2u);
  const auto* a = dynamic_cast<const BoxShape*>(shapes[0].get());
  const auto* b = dynamic_cast<const BoxShape*>(shapes[1].get());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->center(), Vec3(2, 1, 0.5));
  EXPECT_EQ(a->size(), Vec3(1, 2, 1));
  EXPECT_EQ(a->yaw(), 0.0);  // default
  EXPECT_EQ(b->yaw(), 0.5);
  // Closest points through the plugin's shapes: axis-aligned and rotated.
  EXPECT_NEAR((a->closest_point(Vec3(2, 4, 0.5)) - Vec3(2, 2, 0.5)).norm(), 0.0, 1e-15);
  const Vec3 ex(std::cos(0.5), std::sin(0.5), 0);
  EXPECT_NEAR((b->closest_point(Vec3(6, -1, 1) + 3 * ex) - (Vec3(6, -1, 1) + ex)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(src->openings().empty());
  EXPECT_EQ(src->dynamic_count(), 0);
  const auto j = nlohmann::json::parse(src->describe());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[1]["shape"], "box");
  EXPECT_DOUBLE_EQ(j[1]["yaw"].get<double>(), 0.5);
  EXPECT_EQ(j[0]["size"], nlohmann::json::parse("[1,2,1]"));
}

TEST(Boxes, EmptyListIsFine) {
  auto src = make<ObstacleSource>("{type: boxes, boxes: []}");
  EXPECT_TRUE(src->static_shapes().empty());
  EXPECT_EQ(src->describe(), "[]");
  auto none = make<ObstacleSource>("{type: boxes}");
  EXPECT_TRUE(none->static_shapes().empty());
}

TEST(Boxes, ConfigErrors) {
  EXPECT_EQ(error_path("{type: boxes, boxes: [{center: [0, 0, 1], size: [1, 0, 1]}]}"), "test.boxes[0].size[1]");
  EXPECT_EQ(error_path("{type: boxes, boxes: [{center: [0, 0, 1], size: [1, 1, -2]}]}"), "test.boxes[0].size[2]");
  EXPECT_EQ(error_path("{type: boxes, boxes: [{size: [1, 1, 1]}]}"), "test.boxes[0].center");
  EXPECT_EQ(error_path("{type: boxes, boxes: [{center: [0, 0, 1]}]}"), "test.boxes[0].size");
  EXPECT_EQ(error_path("{type: boxes, boxes: [{center: [0, 0], size: [1, 1, 1]}]}"), "test.boxes[0].center");
  EXPECT_EQ(error_path("{type: boxes, boxes: [{center: [0, 0, 1], size: [1, 1, 1], yaw: x}]}"), "test.boxes[0].yaw");
  EXPECT_EQ(error_path("{type: boxes, boxes: [{center: [0, 0, 1], size: [1, 1, 1], color: red}]}"),
            "test.boxes[0].color");
}

}  // namespace
}  // namespace gibbsflock
