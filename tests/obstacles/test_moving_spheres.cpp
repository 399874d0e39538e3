// moving_spheres: positions and velocities at known times (hold at the end,
// loop wrap), beta-point fields, describe() and errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <vector>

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

const char* kTwo =
    "{type: moving_spheres, spheres: ["
    " {radius: 0.2, speed: 0.5, waypoints: [[0, 0, 1], [2, 0, 1], [2, 2, 1]]},"
    " {radius: 0.3, speed: 1.0, loop: true, waypoints: [[0, 0, 1], [3, 0, 1], [3, 4, 1]]}]}";

std::vector<BetaPoint> at(const ObstacleSource& src, double t) {
  std::vector<BetaPoint> out(static_cast<size_t>(src.dynamic_count()));
  src.dynamic_states(t, out);
  return out;
}

void expect_state(const BetaPoint& b, const Vec3& p, const Vec3& v) {
  EXPECT_NEAR((b.p - p).norm(), 0.0, 1e-12) << "p = " << b.p.transpose() << ", want " << p.transpose();
  EXPECT_NEAR((b.v - v).norm(), 0.0, 1e-12) << "v = " << b.v.transpose() << ", want " << v.transpose();
}

TEST(MovingSpheres, OpenPathHoldsAtTheLastWaypoint) {
  auto src = make<ObstacleSource>(kTwo);
  ASSERT_EQ(src->dynamic_count(), 2);
  EXPECT_TRUE(src->static_shapes().empty());
  expect_state(at(*src, 0)[0], Vec3(0, 0, 1), Vec3(0.5, 0, 0));
  expect_state(at(*src, 2)[0], Vec3(1, 0, 1), Vec3(0.5, 0, 0));
  expect_state(at(*src, 5)[0], Vec3(2, 0.5, 1), Vec3(0, 0.5, 0));  // past the corner at t = 4
  expect_state(at(*src, 7.9)[0], Vec3(2, 1.95, 1), Vec3(0, 0.5, 0));
  expect_state(at(*src, 8)[0], Vec3(2, 2, 1), Vec3::Zero());  // length 4 at 0.5 m/s
  expect_state(at(*src, 100)[0], Vec3(2, 2, 1), Vec3::Zero());
}

TEST(MovingSpheres, LoopWrapsBackToTheFirstWaypoint) {
  auto src = make<ObstacleSource>(kTwo);
  // Loop of length 3 + 4 + 5 = 12 at 1 m/s.
  expect_state(at(*src, 0)[1], Vec3(0, 0, 1), Vec3(1, 0, 0));
  expect_state(at(*src, 5)[1], Vec3(3, 2, 1), Vec3(0, 1, 0));
  expect_state(at(*src, 9.5)[1], Vec3(1.5, 2, 1), Vec3(-0.6, -0.8, 0));  // on the closing segment
  expect_state(at(*src, 13)[1], Vec3(1, 0, 1), Vec3(1, 0, 0));           // wrapped once
  expect_state(at(*src, 27.5)[1], Vec3(3, 0.5, 1), Vec3(0, 1, 0));       // wrapped twice
}

TEST(MovingSpheres, BetaPointFields) {
  auto src = make<ObstacleSource>(kTwo);
  const auto s = at(*src, 1.0);
  EXPECT_EQ(s[0].radius, 0.2);
  EXPECT_EQ(s[1].radius, 0.3);
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(s[k].dynamic);
    EXPECT_EQ(s[k].source, k);
  }
  // Constant speed: finite differences match the reported velocity away from corners.
  for (double t : {0.5, 1.5, 6.0, 9.0, 20.0}) {
    const auto a = at(*src, t), b = at(*src, t + 1e-3);
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(((b[k].p - a[k].p) / 1e-3 - a[k].v).norm(), 0.0, 1e-9) << t;
  }
}

TEST(MovingSpheres, DescribeAndEmpty) {
  auto src = make<ObstacleSource>(kTwo);
  const auto j = nlohmann::json::parse(src->describe());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["shape"], "moving_sphere");
  EXPECT_EQ(j[0]["loop"], false);
  EXPECT_EQ(j[1]["loop"], true);
  EXPECT_EQ(j[1]["waypoints"].size(), 3u);
  EXPECT_DOUBLE_EQ(j[1]["radius"].get<double>(), 0.3);
  auto none = make<ObstacleSource>("{type: moving_spheres}");
  EXPECT_EQ(none->dynamic_count(), 0);
  EXPECT_EQ(none->describe(), "[]");
}

TEST(MovingSpheres, ConfigErrors) {
  EXPECT_EQ(error_path("{type: moving_spheres, spheres: [{radius: 0.1, speed: 1, waypoints: [[0, 0, 1]]}]}"),
            "test.spheres[0].waypoints");
  EXPECT_EQ(error_path("{type: moving_spheres, spheres: [{radius: 0.1, speed: 1, waypoints: [[1, 0, 1], [1, 0, 1]]}]}"),
            "test.spheres[0].waypoints");
  EXPECT_EQ(error_path("{type: moving_spheres, spheres: [{radius: 0, speed: 1, waypoints: [[0, 0, 1], [1, 0, 1]]}]}"),
            "test.spheres[0].radius");
  EXPECT_EQ(error_path("{type: moving_spheres, spheres: [{radius: 0.1, speed: 0, waypoints: [[0, 0, 1], [1, 0, 1]]}]}"),
            "test.spheres[0].speed");
  EXPECT_EQ(error_path("{type: moving_spheres, spheres: [{radius: 0.1, speed: 1}]}"), "test.spheres[0].waypoints");
  EXPECT_EQ(error_path("{type: moving_spheres, spheres: [{radius: 0.1, speed: 1, waypoints: [[0, 0], [1, 0]]}]}")
                .rfind("test.spheres[0].waypoints", 0),
            0u);
}

}  // namespace
}  // namespace gibbsflock
