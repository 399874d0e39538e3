// Static shapes shared by the obstacle plugins (and their common base), and
// polyline walking shared by the references and the moving spheres.
//
// Closest points are computed analytically (FCL is used for broadphase
// culling only: its narrowphase nearest points are unreliable in penetration,
// fcl issues #275, #403 and #570 on GitHub, open for FCL 0.7). The shapes
// describe themselves for collision checks as a CollisionShape; no FCL here
// (gibbsflock/fcl_shapes.hpp makes FCL objects of them).
//
// Create shapes through the make_* functions. The SDK is linked statically, so
// they run in the calling plugin and a shape's code lives in that plugin's
// library; the registry loads libraries with RTLD_NODELETE, so it stays mapped.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {

// A box of full extents `size`, centred at `center`, rotated by `yaw` [rad] about z.
class BoxShape final : public StaticShape {
 public:
  BoxShape(const Vec3& center, const Vec3& size, double yaw = 0.0);
  Vec3 closest_point(const Vec3& p) const override;
  bool contains(const Vec3& p) const override;  // closed: the surface is inside
  // A box of extents size(), rotated by yaw about z, centred at center().
  CollisionShape collision_shape() const override;
  // {"shape":"box","center":[x,y,z],"size":[sx,sy,sz],"yaw":yaw}
  std::string describe() const override;

  const Vec3& center() const { return center_; }
  const Vec3& size() const { return size_; }
  double yaw() const { return yaw_; }

 private:
  Vec3 to_local(const Vec3& p) const;
  Vec3 to_world(const Vec3& q) const;
  Vec3 center_, size_, half_;
  double yaw_, cos_, sin_;
};

// A vertical solid cylinder: axis through (center_xy, z), z in [z_min, z_max].
class CylinderShape final : public StaticShape {
 public:
  CylinderShape(const Eigen::Vector2d& center_xy, double radius, double z_min, double z_max);
  Vec3 closest_point(const Vec3& p) const override;
  bool contains(const Vec3& p) const override;
  // The primitive's axis is its local z, so the pose is a pure translation to the mid-height.
  CollisionShape collision_shape() const override;
  // {"shape":"cylinder","center":[x,y],"radius":r,"z_min":a,"z_max":b}
  std::string describe() const override;

  const Eigen::Vector2d& center_xy() const { return center_; }
  double radius() const { return radius_; }
  double z_min() const { return z_min_; }
  double z_max() const { return z_max_; }

 private:
  Eigen::Vector2d center_;
  double radius_, z_min_, z_max_;
};

std::shared_ptr<const StaticShape> make_box(const Vec3& center, const Vec3& size, double yaw = 0.0);
std::shared_ptr<const StaticShape> make_cylinder(const Eigen::Vector2d& center_xy, double radius, double z_min,
                                                 double z_max);

// JSON helpers for describe(): a number that round-trips (non-finite as null),
// a vector as a JSON array, and a JSON array of the shapes' descriptions.
std::string json_number(double x);
std::string json_vector(const double* data, int n);
inline std::string json_vector(const Vec3& v) { return json_vector(v.data(), 3); }
std::string describe_shapes(const std::vector<std::shared_ptr<const StaticShape>>& shapes);

// An obstacle plugin whose obstacles are static shapes: it reports them as
// they are and describes them for figures.
class StaticShapeSource : public ObstacleSource {
 public:
  std::vector<std::shared_ptr<const StaticShape>> static_shapes() const override { return shapes_; }
  std::string describe() const override { return describe_shapes(shapes_); }

 protected:
  std::vector<std::shared_ptr<const StaticShape>> shapes_;
};

// Where a point moving along a polyline is.
struct PolylinePoint {
  Vec3 p = Vec3::Zero();
  Vec3 tangent = Vec3::Zero();  // unit direction of travel; zero at the end of an open polyline
};

// A polyline walked by arc length. Zero-length segments are skipped.
class Polyline {
 public:
  Polyline() = default;
  // closed: a last segment goes back from the last point to the first.
  explicit Polyline(std::vector<Vec3> points, bool closed = false);
  double length() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }
  bool closed() const { return closed_; }
  const std::vector<Vec3>& points() const { return points_; }
  // The point at arc length s. Open: s is clamped to [0, length], and at
  // s >= length the tangent is zero. Closed: s wraps modulo length.
  PolylinePoint at(double s) const;

 private:
  std::vector<Vec3> points_;  // vertices, with the first repeated at the end when closed
  std::vector<double> cumulative_;  // arc length at each vertex
  bool closed_ = false;
};

// Convenience: the position at arc length s along an open (or closed) polyline.
Vec3 polyline_point(const std::vector<Vec3>& points, double s, bool closed = false);

// Converts a Params point list (vectors of 3 doubles) into Vec3s.
std::vector<Vec3> to_vec3_list(const std::vector<std::vector<double>>& points);

}  // namespace gibbsflock
