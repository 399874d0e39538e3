// StaticWorld: the FCL broadphase gives exactly the brute-force set of
// beta-points, from several threads at once; clearance; the doors scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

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
const char* kPillars = "{type: cylinders, cylinders: [{center: [8, 1.2], radius: 0.15}, {center: [8, -1.2], radius: 0.15}]}";
const char* kBoxes =
    "{type: boxes, boxes: [{center: [2.5, 0, 0.5], size: [0.6, 0.4, 1.0], yaw: 0.6},"
    "                      {center: [13, 2, 2], size: [1, 2, 0.5], yaw: -1.1},"
    "                      {center: [8, 0, 2.8], size: [3, 0.3, 0.2]}]}";

// The doors scene's static shapes plus some rotated boxes, in source order.
std::unique_ptr<StaticWorld> make_world(bool with_boxes = true) {
  std::vector<std::shared_ptr<const StaticShape>> shapes;
  std::vector<Opening> openings;
  std::vector<std::string> sources = {kDoors, kPillars};
  if (with_boxes) sources.push_back(kBoxes);
  for (const auto& y : sources) {
    auto src = make<ObstacleSource>(y);
    for (auto& s : src->static_shapes()) shapes.push_back(s);
    for (auto& o : src->openings()) openings.push_back(o);
  }
  return std::make_unique<StaticWorld>(shapes, openings, Vec3(0, -3, 0), Vec3(16, 3, 3));
}

std::vector<BetaPoint> brute_force(const World& w, const Vec3& p, double range) {
  std::vector<BetaPoint> out;
  for (size_t k = 0; k < w.shapes().size(); ++k) {
    const Vec3 c = w.shapes()[k]->closest_point(p);
    if ((p - c).norm() <= range) {
      BetaPoint b;
      b.p = c;
      b.source = static_cast<int32_t>(k);
      out.push_back(b);
    }
  }
  return out;
}

void expect_same(const std::vector<BetaPoint>& got, const std::vector<BetaPoint>& want, const Vec3& p, double r) {
  ASSERT_EQ(got.size(), want.size()) << "p = " << p.transpose() << ", range " << r;
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].source, want[k].source);
    EXPECT_EQ(got[k].p, want[k].p);
    EXPECT_EQ(got[k].v, Vec3::Zero());
    EXPECT_EQ(got[k].radius, 0.0);
    EXPECT_FALSE(got[k].dynamic);
  }
}

TEST(StaticWorld, HoldsTheShapesOpeningsAndArena) {
  auto w = make_world();
  EXPECT_EQ(w->shapes().size(), 14u + 2u + 3u);
  EXPECT_EQ(w->openings().size(), 4u);
  EXPECT_EQ(w->arena_min(), Vec3(0, -3, 0));
  EXPECT_EQ(w->arena_max(), Vec3(16, 3, 3));
}

TEST(StaticWorld, BroadphaseEqualsBruteForceOnRandomPoints) {
  auto w = make_world();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(-0.5, 16.5), uy(-3.5, 3.5), uz(-0.5, 3.5), ur(0.0, 1.5);
  int nonempty = 0, culled = 0, pruned_exactly = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    const double r = k % 4 == 0 ? 0.4631 : ur(rng);
    std::vector<BetaPoint> got;
    w->static_points(p, r, got);
    const auto want = brute_force(*w, p, r);
    expect_same(got, want, p, r);
    if (::testing::Test::HasFailure()) return;
    nonempty += !got.empty();
    const auto cand = w->candidates(p, r);
    culled += cand.size() < w->shapes().size();
    pruned_exactly += cand.size() > got.size();  // AABB overlap without the surface within range
  }
  // The test is not vacuous: points see obstacles, the tree culls, and the exact test matters.
  EXPECT_GT(nonempty, 2000);
  EXPECT_EQ(culled, 20000);
  EXPECT_GT(pruned_exactly, 100);
}

TEST(StaticWorld, BroadphaseNearTheDoors) {
  // Dense points around the first wall, where several boxes are close together.
  auto w = make_world(false);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(4.3, 5.7), uy(-3, 3), uz(0, 3), ur(0.05, 0.8);
  for (int k = 0; k < 5000; ++k) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    const double r = ur(rng);
    std::vector<BetaPoint> got;
    w->static_points(p, r, got);
    expect_same(got, brute_force(*w, p, r), p, r);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(StaticWorld, PointInsideADoorwayOfTheDoorsScene) {
  auto w = make_world(false);
  // Off-centre in the purple opening of wall x = 5 (y in [-2, -1], z in [0.7, 1.7]).
  const Vec3 p(5, -1.3, 1.0);
  std::vector<BetaPoint> pts;
  w->static_points(p, 0.4631, pts);
  ASSERT_EQ(pts.size(), 2u);
  // Frame box between the openings (face y = -1) and the box below the opening (top z = 0.7), both at 0.3 m.
  std::vector<Vec3> want = {Vec3(5, -1.3, 0.7), Vec3(5, -1.0, 1.0)};
  for (const Vec3& q : want) {
    const bool found = std::any_of(pts.begin(), pts.end(), [&](const BetaPoint& b) { return (b.p - q).norm() < 1e-12; });
    EXPECT_TRUE(found) << q.transpose();
  }
  for (const BetaPoint& b : pts) EXPECT_NEAR((b.p - p).norm(), 0.3, 1e-12);
  EXPECT_LT(pts[0].source, pts[1].source);  // shape-index order
  EXPECT_NEAR(w->clearance(p), 0.3, 1e-12);
  // With a longer range, the other two frame boxes at 0.7 m appear too.
  pts.clear();
  w->static_points(p, 0.75, pts);
  EXPECT_EQ(pts.size(), 4u);
}

TEST(StaticWorld, ApproachingAWallAndAPillar) {
  auto w = make_world(false);
  std::vector<BetaPoint> pts;
  w->static_points(Vec3(4.7, 0, 1.2), 0.4631, pts);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR((pts[0].p - Vec3(4.95, 0, 1.2)).norm(), 0.0, 1e-12);
  const int wall_box = pts[0].source;
  EXPECT_NEAR(w->shapes()[static_cast<size_t>(wall_box)]->closest_point(Vec3(4.7, 0, 1.2)).x(), 4.95, 1e-12);
  // Pillar at (8, 1.2), radius 0.15: from (8, 0.8, 1.5) the side point (8, 1.05, 1.5).
  pts.clear();
  w->static_points(Vec3(8, 0.8, 1.5), 0.4631, pts);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR((pts[0].p - Vec3(8, 1.05, 1.5)).norm(), 0.0, 1e-12);
  EXPECT_EQ(pts[0].source, 14);  // the first pillar follows the 14 wall boxes (0..13)
}

TEST(StaticWorld, RangeIsInclusiveAndTouchingGivesZero) {
  const StaticWorld w({make_box(Vec3(0, 0, 0), Vec3(2, 2, 2))}, {}, Vec3(-5, -5, -5), Vec3(5, 5, 5));
  std::vector<BetaPoint> pts;
  w.static_points(Vec3(1.5, 0, 0), 0.5, pts);  // exactly at range
  EXPECT_EQ(pts.size(), 1u);
  pts.clear();
  w.static_points(Vec3(1.5, 0, 0), 0.4999, pts);
  EXPECT_TRUE(pts.empty());
  pts.clear();
  w.static_points(Vec3(1, 0.2, 0.3), 0.0, pts);  // on the face
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].p, Vec3(1, 0.2, 0.3));
  EXPECT_EQ(w.clearance(Vec3(1, 0.2, 0.3)), 0.0);
  // Appends, never clears.
  w.static_points(Vec3(1.2, 0, 0), 0.5, pts);
  EXPECT_EQ(pts.size(), 2u);
}

TEST(StaticWorld, Clearance) {
  auto w = make_world(false);
  EXPECT_NEAR(w->clearance(Vec3(5, -1.5, 1.2)), 0.5, 1e-12);   // centre of an opening
  EXPECT_NEAR(w->clearance(Vec3(5, 0, 1.0)), -0.05, 1e-12);    // in the wall's mid-plane
  EXPECT_NEAR(w->clearance(Vec3(8, 1.2, 1.0)), -0.15, 1e-12);  // on a pillar's axis
  EXPECT_NEAR(w->clearance(Vec3(2, 0, 1.2)), 2.95, 1e-12);     // in front of the first wall
  EXPECT_NEAR(w->clearance(Vec3(8, 0, 1.2)), 1.05, 1e-12);     // between the pillars
  const StaticWorld empty({}, {}, Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_EQ(empty.clearance(Vec3(0.5, 0.5, 0.5)), std::numeric_limits<double>::infinity());
  std::vector<BetaPoint> pts;
  empty.static_points(Vec3(0.5, 0.5, 0.5), 10.0, pts);
  EXPECT_TRUE(pts.empty());
}

TEST(StaticWorld, SameResultsFromTwoThreads) {
  auto w = make_world();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(0, 16), uy(-3, 3), uz(0, 3);
  std::vector<Vec3> points(20000);
  for (auto& p : points) p = Vec3(ux(rng), uy(rng), uz(rng));
  auto run = [&](std::vector<std::vector<BetaPoint>>& out) {
    out.assign(points.size(), {});
    for (size_t k = 0; k < points.size(); ++k) w->static_points(points[k], 0.8, out[k]);
  };
  std::vector<std::vector<BetaPoint>> serial, a, b;
  run(serial);
  std::thread ta([&] { run(a); });
  std::thread tb([&] { run(b); });
  ta.join();
  tb.join();
  size_t total = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    expect_same(a[k], serial[k], points[k], 0.8);
    expect_same(b[k], serial[k], points[k], 0.8);
    if (::testing::Test::HasFailure()) return;
    total += serial[k].size();
  }
  EXPECT_GT(total, 1000u);
}

}  // namespace
}  // namespace gibbsflock
