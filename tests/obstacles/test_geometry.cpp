// Analytic closest points of the static shapes, cross-checked against FCL's
// distance for separated pairs, plus the JSON descriptions and polylines.
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "gibbsflock/fcl_shapes.hpp"
#include "gibbsflock/geometry.hpp"

namespace gibbsflock {
namespace {

void expect_vec(const Vec3& got, const Vec3& want, double tol = 1e-12) {
  EXPECT_NEAR((got - want).norm(), 0.0, tol) << "got [" << got.transpose() << "], want [" << want.transpose() << "]";
}

// ---------------------------------------------------------------- boxes

TEST(BoxShape, FaceRegionFromEachSide) {
  const BoxShape box(Vec3(1, 2, 3), Vec3(2, 4, 6));  // x in [0,2], y in [0,4], z in [0,6]
  expect_vec(box.closest_point(Vec3(5, 1, 2)), Vec3(2, 1, 2));     // +x
  expect_vec(box.closest_point(Vec3(-1.5, 3, 5)), Vec3(0, 3, 5));  // -x
  expect_vec(box.closest_point(Vec3(0.5, 7, 1)), Vec3(0.5, 4, 1)); // +y
  expect_vec(box.closest_point(Vec3(1.5, -2, 4)), Vec3(1.5, 0, 4));  // -y
  expect_vec(box.closest_point(Vec3(1, 1, 9)), Vec3(1, 1, 6));     // +z
  expect_vec(box.closest_point(Vec3(1, 3, -0.25)), Vec3(1, 3, 0)); // -z
  EXPECT_DOUBLE_EQ(signed_distance(box, Vec3(5, 1, 2)), 3.0);
  EXPECT_DOUBLE_EQ(signed_distance(box, Vec3(1, 3, -0.25)), 0.25);
  EXPECT_FALSE(box.contains(Vec3(5, 1, 2)));
}

TEST(BoxShape, EdgeAndCornerRegions) {
  const BoxShape box(Vec3(0, 0, 0), Vec3(2, 2, 2));
  // Edge region (outside in x and y, inside in z): the closest point is on the edge x=1, y=1.
  expect_vec(box.closest_point(Vec3(2, 3, 0.5)), Vec3(1, 1, 0.5));
  EXPECT_DOUBLE_EQ(signed_distance(box, Vec3(2, 3, 0.5)), std::sqrt(1.0 + 4.0));
  // Corner region: the corner (1,-1,1).
  expect_vec(box.closest_point(Vec3(2, -3, 4)), Vec3(1, -1, 1));
  EXPECT_DOUBLE_EQ(signed_distance(box, Vec3(2, -3, 4)), std::sqrt(1.0 + 4.0 + 9.0));
  expect_vec(box.closest_point(Vec3(-4, -4, -4)), Vec3(-1, -1, -1));
}

TEST(BoxShape, PointInsideGoesToTheNearestFace) {
  const BoxShape box(Vec3(0, 0, 0), Vec3(2, 2, 2));
  // Depths: x 0.5, y 0.9, z 0.8 -> the +x face.
  EXPECT_TRUE(box.contains(Vec3(0.5, 0.1, -0.2)));
  expect_vec(box.closest_point(Vec3(0.5, 0.1, -0.2)), Vec3(1, 0.1, -0.2));
  EXPECT_DOUBLE_EQ(signed_distance(box, Vec3(0.5, 0.1, -0.2)), -0.5);
  // Depths: x 0.7, y 0.6, z 0.2 -> the -z face.
  expect_vec(box.closest_point(Vec3(-0.3, 0.4, -0.8)), Vec3(-0.3, 0.4, -1));
  EXPECT_NEAR(signed_distance(box, Vec3(-0.3, 0.4, -0.8)), -0.2, 1e-15);
  // Thin wall box like the doors: the mid-plane point goes to the nearer x face.
  const BoxShape wall(Vec3(5, 0, 1.25), Vec3(0.1, 2, 2.5));
  expect_vec(wall.closest_point(Vec3(5.01, 0, 1.2)), Vec3(5.05, 0, 1.2), 1e-12);
  EXPECT_NEAR(signed_distance(wall, Vec3(5.01, 0, 1.2)), -0.04, 1e-12);
}

TEST(BoxShape, PointOnAFaceHasDistanceZero) {
  const BoxShape box(Vec3(0, 0, 0), Vec3(2, 2, 2));
  const Vec3 p(1, 0.3, -0.4);
  EXPECT_TRUE(box.contains(p));  // closed set
  expect_vec(box.closest_point(p), p);
  EXPECT_EQ(signed_distance(box, p), 0.0);
  const Vec3 corner(1, 1, 1);
  expect_vec(box.closest_point(corner), corner);
  EXPECT_EQ(signed_distance(box, corner), 0.0);
}

TEST(BoxShape, RotatedByYaw) {
  const double yaw = M_PI / 4;
  const Vec3 c(1, 2, 0.5);
  const BoxShape box(c, Vec3(2, 1, 1), yaw);  // local x half 1, local y half 0.5
  const Vec3 ex(std::cos(yaw), std::sin(yaw), 0), ey(-std::sin(yaw), std::cos(yaw), 0);
  expect_vec(box.closest_point(c + 3 * ex), c + 1 * ex);
  EXPECT_NEAR(signed_distance(box, c + 3 * ex), 2.0, 1e-12);
  expect_vec(box.closest_point(c + 2 * ey + 0.2 * ex), c + 0.5 * ey + 0.2 * ex);
  // Corner region in the box's frame.
  expect_vec(box.closest_point(c + 2 * ex - 2 * ey + Vec3(0, 0, 3)), c + ex - 0.5 * ey + Vec3(0, 0, 0.5));
  // A point inside the world-axis-aligned AABB but outside the rotated box.
  const Vec3 q = c + Vec3(0.9, -0.9, 0);  // local (0, -1.27): outside in local y
  EXPECT_FALSE(box.contains(q));
  EXPECT_NEAR(signed_distance(box, q), 0.9 * std::sqrt(2.0) - 0.5, 1e-12);
  EXPECT_TRUE(box.contains(c + 0.9 * ex + 0.4 * ey));
}

TEST(BoxShape, FclGeometryAndPose) {
  const BoxShape box(Vec3(1, 2, 3), Vec3(0.1, 2, 2.5), 0.3);
  const CollisionShape c = box.collision_shape();
  EXPECT_EQ(c.kind, CollisionShape::Kind::Box);
  auto g = std::dynamic_pointer_cast<fcl::Boxd>(fcl_geometry(c));
  ASSERT_TRUE(g);
  expect_vec(g->side, Vec3(0.1, 2, 2.5));
  const fcl::Transform3d tf = fcl_transform(c);
  expect_vec(tf.translation(), Vec3(1, 2, 3));
  EXPECT_NEAR((tf.linear() - Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix()).norm(), 0.0, 1e-15);
  EXPECT_THROW(BoxShape(Vec3::Zero(), Vec3(1, 0, 1)), std::invalid_argument);
}

// ------------------------------------------------------------- cylinders

TEST(CylinderShape, SideTopCapAndRim) {
  const CylinderShape cyl(Eigen::Vector2d(1, 2), 0.5, 0.0, 3.0);
  // From the side.
  expect_vec(cyl.closest_point(Vec3(3, 2, 1.5)), Vec3(1.5, 2, 1.5));
  EXPECT_DOUBLE_EQ(signed_distance(cyl, Vec3(3, 2, 1.5)), 1.5);
  expect_vec(cyl.closest_point(Vec3(1, 0, 0.2)), Vec3(1, 1.5, 0.2));
  // Above the top cap (within the radius).
  expect_vec(cyl.closest_point(Vec3(1.2, 2.1, 4)), Vec3(1.2, 2.1, 3));
  EXPECT_DOUBLE_EQ(signed_distance(cyl, Vec3(1.2, 2.1, 4)), 1.0);
  // Below the bottom cap.
  expect_vec(cyl.closest_point(Vec3(0.8, 2.3, -0.5)), Vec3(0.8, 2.3, 0));
  // At the rim: outside radially and above.
  expect_vec(cyl.closest_point(Vec3(3, 2, 5)), Vec3(1.5, 2, 3));
  EXPECT_DOUBLE_EQ(signed_distance(cyl, Vec3(3, 2, 5)), 2.5);  // sqrt(1.5^2 + 2^2)
  expect_vec(cyl.closest_point(Vec3(1, 5, -4)), Vec3(1, 2.5, 0));
}

TEST(CylinderShape, InsideAndOnTheSurface) {
  const CylinderShape cyl(Eigen::Vector2d(1, 2), 0.5, 0.0, 3.0);
  EXPECT_TRUE(cyl.contains(Vec3(1.4, 2, 1.5)));
  expect_vec(cyl.closest_point(Vec3(1.4, 2, 1.5)), Vec3(1.5, 2, 1.5));
  EXPECT_NEAR(signed_distance(cyl, Vec3(1.4, 2, 1.5)), -0.1, 1e-12);
  expect_vec(cyl.closest_point(Vec3(1, 2.1, 2.9)), Vec3(1, 2.1, 3));  // top cap nearer
  EXPECT_NEAR(signed_distance(cyl, Vec3(1, 2.1, 2.9)), -0.1, 1e-12);
  expect_vec(cyl.closest_point(Vec3(1.1, 2, 0.05)), Vec3(1.1, 2, 0));  // bottom cap nearer
  // On the axis: the side is nearest (0.5 < 1.5); any side point is correct, at distance 0.5.
  EXPECT_NEAR(signed_distance(cyl, Vec3(1, 2, 1.5)), -0.5, 1e-15);
  const Vec3 cp = cyl.closest_point(Vec3(1, 2, 1.5));
  EXPECT_NEAR((cp.head<2>() - Eigen::Vector2d(1, 2)).norm(), 0.5, 1e-15);
  // Touching the side.
  expect_vec(cyl.closest_point(Vec3(1, 2.5, 1)), Vec3(1, 2.5, 1));
  EXPECT_EQ(signed_distance(cyl, Vec3(1, 2.5, 1)), 0.0);
  EXPECT_FALSE(cyl.contains(Vec3(1, 2.5 + 1e-9, 1)));
}

TEST(CylinderShape, FclGeometryAndPose) {
  const CylinderShape cyl(Eigen::Vector2d(8, 1.2), 0.15, 0.5, 3.0);
  const CollisionShape c = cyl.collision_shape();
  EXPECT_EQ(c.kind, CollisionShape::Kind::Cylinder);
  auto g = std::dynamic_pointer_cast<fcl::Cylinderd>(fcl_geometry(c));
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->radius, 0.15);
  EXPECT_DOUBLE_EQ(g->lz, 2.5);
  expect_vec(fcl_transform(c).translation(), Vec3(8, 1.2, 1.75));
  EXPECT_NEAR((fcl_transform(c).linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 0.0);
  // The world AABB that FCL computes from geometry + pose is the cylinder's.
  fcl::CollisionObjectd obj(fcl_geometry(c), fcl_transform(c));
  obj.computeAABB();
  expect_vec(obj.getAABB().min_, Vec3(7.85, 1.05, 0.5), 1e-12);
  expect_vec(obj.getAABB().max_, Vec3(8.15, 1.35, 3.0), 1e-12);
  EXPECT_THROW(CylinderShape(Eigen::Vector2d(0, 0), 0.1, 1.0, 1.0), std::invalid_argument);
}

// ------------------------------------------------- FCL distance cross-check

// FCL's sphere-shape distance for a separated pair: the distance from the
// sphere centre to the shape is min_distance + r; its nearest point on the shape.
struct FclResult {
  double distance;
  Vec3 on_shape;
};
FclResult fcl_sphere_distance(const StaticShape& shape, const Vec3& p, double r) {
  fcl::CollisionObjectd a(fcl_geometry(shape.collision_shape()), fcl_transform(shape.collision_shape()));
  fcl::CollisionObjectd b(std::make_shared<fcl::Sphered>(r), fcl::Transform3d(Eigen::Translation3d(p)));
  fcl::DistanceRequestd req(true);
  fcl::DistanceResultd res;
  res.clear();
  fcl::distance(&a, &b, req, res);
  const Vec3 on_shape = res.o1 == a.collisionGeometry().get() ? res.nearest_points[0] : res.nearest_points[1];
  return {res.min_distance + r, on_shape};
}

TEST(FclCrossCheck, SeparatedSphereBox) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  const BoxShape boxes[] = {BoxShape(Vec3(0.2, -0.1, 0.3), Vec3(1.0, 0.6, 2.0)),
                            BoxShape(Vec3(1, 2, 0.5), Vec3(2, 1, 1), 0.7)};
  int checked = 0;
  for (const BoxShape& box : boxes) {
    for (int k = 0; k < 300; ++k) {
      const Vec3 p(u(rng), u(rng), u(rng));
      const double r = 0.05;
      const double ours = signed_distance(box, p);
      if (ours < r + 0.05) continue;  // separated pairs only
      const FclResult f = fcl_sphere_distance(box, p, r);
      EXPECT_NEAR(ours, f.distance, 1e-9) << "p = " << p.transpose();
      EXPECT_NEAR((box.closest_point(p) - f.on_shape).norm(), 0.0, 1e-9) << "p = " << p.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(FclCrossCheck, SeparatedSphereCylinder) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  const CylinderShape cyl(Eigen::Vector2d(0.3, -0.2), 0.4, -0.5, 1.0);
  int checked = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double r = 0.05;
    const double ours = signed_distance(cyl, p);
    if (ours < r + 0.05) continue;
    const FclResult f = fcl_sphere_distance(cyl, p, r);
    EXPECT_NEAR(ours, f.distance, 1e-9) << "p = " << p.transpose();
    EXPECT_NEAR((cyl.closest_point(p) - f.on_shape).norm(), 0.0, 1e-9) << "p = " << p.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 250);
}

// ------------------------------------------------------------ describe()

TEST(Describe, BoxAndCylinderAreJsonObjects) {
  const BoxShape box(Vec3(5, 0, 1.25), Vec3(0.1, 2, 2.5));
  EXPECT_EQ(box.describe(), R"({"shape":"box","center":[5,0,1.25],"size":[0.1,2,2.5],"yaw":0})");
  const CylinderShape cyl(Eigen::Vector2d(8, -1.2), 0.15, 0, 3);
  EXPECT_EQ(cyl.describe(), R"({"shape":"cylinder","center":[8,-1.2],"radius":0.15,"z_min":0,"z_max":3})");
  const auto j = nlohmann::json::parse(describe_shapes({make_box(Vec3(1, 2, 3), Vec3(1, 1, 1), 0.25),
                                                        make_cylinder(Eigen::Vector2d(0, 0), 1, 0, 2)}));
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["shape"], "box");
  EXPECT_DOUBLE_EQ(j[0]["yaw"].get<double>(), 0.25);
  EXPECT_EQ(j[1]["shape"], "cylinder");
  EXPECT_EQ(json_number(0.1 + 0.2), "0.30000000000000004");  // round-trips
  EXPECT_EQ(json_number(std::nan("")), "null");
}

// ------------------------------------------------------------- polylines

TEST(Polyline, WalksByArcLength) {
  const Polyline line({Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(3, 0, 0), Vec3(3, 4, 0)});  // with a repeated point
  EXPECT_DOUBLE_EQ(line.length(), 7.0);
  expect_vec(line.at(0).p, Vec3(0, 0, 0));
  expect_vec(line.at(0).tangent, Vec3(1, 0, 0));
  expect_vec(line.at(1.5).p, Vec3(1.5, 0, 0));
  expect_vec(line.at(3).p, Vec3(3, 0, 0));
  expect_vec(line.at(3).tangent, Vec3(0, 1, 0));  // the zero-length segment is skipped
  expect_vec(line.at(5).p, Vec3(3, 2, 0));
  expect_vec(line.at(7).p, Vec3(3, 4, 0));
  expect_vec(line.at(7).tangent, Vec3::Zero());
  expect_vec(line.at(100).p, Vec3(3, 4, 0));
  expect_vec(line.at(-1).p, Vec3(0, 0, 0));
  expect_vec(polyline_point({Vec3(0, 0, 0), Vec3(0, 0, 2)}, 0.5), Vec3(0, 0, 0.5));
}

TEST(Polyline, ClosedWraps) {
  const Polyline loop({Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(3, 4, 0)}, true);
  EXPECT_DOUBLE_EQ(loop.length(), 12.0);
  expect_vec(loop.at(9.5).p, Vec3(1.5, 2, 0), 1e-12);  // 2.5 along the closing segment from (3,4)
  expect_vec(loop.at(9.5).tangent, Vec3(-0.6, -0.8, 0), 1e-12);
  expect_vec(loop.at(12 + 1).p, Vec3(1, 0, 0), 1e-12);
  expect_vec(loop.at(-1).p, Vec3(0.6, 0.8, 0), 1e-12);
  expect_vec(loop.at(12).p, Vec3(0, 0, 0), 1e-12);
  const Polyline single({Vec3(1, 2, 3)});
  EXPECT_EQ(single.length(), 0.0);
  expect_vec(single.at(5).p, Vec3(1, 2, 3));
  expect_vec(single.at(5).tangent, Vec3::Zero());
}

}  // namespace
}  // namespace gibbsflock
