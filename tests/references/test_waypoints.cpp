// waypoints reference: constant speed along the polyline, hold at the end,
// end_time, the direction of v_r, and the errors.
#include <gtest/gtest.h>

#include <cmath>

#include "support/plugin_test.hpp"

namespace gibbsflock {
namespace {

using testing::make;

// The purple group's reference of the doors scene: length 3 + 2 + 5 + 2 + 3 = 15 m.
const char* kPurple =
    "{type: waypoints, speed: 0.25, points: [[1, -1.5, 1.2], [4, -1.5, 1.2], [6, -1.5, 1.2], [10, 1.5, 1.2],"
    " [12, 1.5, 1.2], [15, 1.5, 1.2]]}";

std::string error_path(const std::string& yaml, const SceneInfo& scene = testing::default_scene()) {
  try {
    make<Reference>(yaml, scene);
  } catch (const ConfigError& e) {
    return e.path();
  }
  return "<no error>";
}

void expect_vec(const Vec3& got, const Vec3& want, double tol = 1e-12) {
  EXPECT_NEAR((got - want).norm(), 0.0, tol) << "got [" << got.transpose() << "], want [" << want.transpose() << "]";
}

TEST(Waypoints, EndTimeAndKnownPositions) {
  auto ref = make<Reference>(kPurple);
  EXPECT_DOUBLE_EQ(ref->end_time(), 60.0);
  expect_vec(ref->sample(0).p, Vec3(1, -1.5, 1.2));
  expect_vec(ref->sample(0).v, Vec3(0.25, 0, 0));
  expect_vec(ref->sample(12).p, Vec3(4, -1.5, 1.2));
  // On the diagonal (6,-1.5) -> (10,1.5), direction (0.8, 0.6, 0): at s = 7.5, the crossing point.
  expect_vec(ref->sample(30).p, Vec3(8, 0, 1.2));
  expect_vec(ref->sample(30).v, Vec3(0.2, 0.15, 0));
  expect_vec(ref->sample(50).p, Vec3(12.5, 1.5, 1.2));
  expect_vec(ref->sample(50).v, Vec3(0.25, 0, 0));
}

TEST(Waypoints, ConstantSpeedThenHoldAtTheEnd) {
  auto ref = make<Reference>(kPurple);
  const double dt = 0.05;
  double length = 0.0;
  for (double t = 0; t < 60.0 - 1e-9; t += dt) {
    const ReferenceSample s = ref->sample(t);
    EXPECT_NEAR(s.v.norm(), 0.25, 1e-12) << t;
    length += (ref->sample(t + dt).p - s.p).norm();
  }
  EXPECT_NEAR(length, 15.0, 0.01);  // chords cut the three corners a little
  for (double t : {60.0, 60.05, 80.0, 1e6}) {
    expect_vec(ref->sample(t).p, Vec3(15, 1.5, 1.2));
    EXPECT_EQ(ref->sample(t).v, Vec3::Zero()) << t;
  }
  // Position is the integral of velocity (away from corners).
  for (double t : {3.0, 20.0, 40.0, 55.0}) {
    const double h = 1e-4;
    expect_vec((ref->sample(t + h).p - ref->sample(t).p) / h, ref->sample(t).v, 1e-9);
  }
}

TEST(Waypoints, VelocityPointsAlongEachSegment) {
  auto ref = make<Reference>("{type: waypoints, speed: 0.2, points: [[0, 0, 1], [0, 0, 2], [-1, 0, 2]]}");
  EXPECT_DOUBLE_EQ(ref->end_time(), 10.0);
  expect_vec(ref->sample(2).v, Vec3(0, 0, 0.2));  // up
  expect_vec(ref->sample(7).v, Vec3(-0.2, 0, 0));  // then -x
  expect_vec(ref->sample(7).p, Vec3(-0.4, 0, 2));
}

TEST(Waypoints, SinglePointHoldsFromTheStart) {
  auto ref = make<Reference>("{type: waypoints, points: [[3, 2, 1]]}");
  EXPECT_EQ(ref->end_time(), 0.0);
  expect_vec(ref->sample(0).p, Vec3(3, 2, 1));
  EXPECT_EQ(ref->sample(5).v, Vec3::Zero());
}

TEST(Waypoints, ConfigErrors) {
  // Faster than the robots can fly (v_max = 0.3 in the default scene).
  EXPECT_EQ(error_path("{type: waypoints, speed: 0.31, points: [[0, 0, 1], [1, 0, 1]]}"), "test.speed");
  EXPECT_EQ(error_path("{type: waypoints, speed: 0.3, points: [[0, 0, 1], [1, 0, 1]]}"), "<no error>");
  SceneInfo slow = testing::default_scene();
  slow.limits.v_max = 0.2;
  EXPECT_EQ(error_path(kPurple, slow), "test.speed");
  EXPECT_EQ(error_path("{type: waypoints, speed: 0, points: [[0, 0, 1]]}"), "test.speed");
  EXPECT_EQ(error_path("{type: waypoints, speed: 0.2, points: []}"), "test.points");
  EXPECT_EQ(error_path("{type: waypoints, speed: 0.2}"), "test.points");
  EXPECT_EQ(error_path("{type: waypoints, speed: 0.2, points: [[0, 0]]}").rfind("test.points", 0), 0u);
}

}  // namespace
}  // namespace gibbsflock
