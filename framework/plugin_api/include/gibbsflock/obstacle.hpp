// Obstacle sources and the static world the host builds from them.
//
// No collision library appears here: a shape describes itself for collision
// checks as a `CollisionShape` (a convex primitive and its pose), which the
// host turns into FCL objects for its broadphase (framework/src/world.cpp) and
// a plugin may turn into FCL objects with the SDK's gibbsflock/fcl_shapes.hpp.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/plugin.hpp"

namespace gibbsflock {

// The convex primitive a static shape occupies, for collision checks: the
// host's broadphase culls with its bounding box, planners may collide with it.
// In the primitive's own frame it is centred at the origin (FCL's conventions):
// a box of full extents `size`, a cylinder of `radius` whose axis is the local
// z and of height `length`, or a sphere of `radius`. `rotation` and
// `translation` place that frame in the world (x_world = rotation x + translation).
struct CollisionShape {
  enum class Kind : int32_t { Box, Cylinder, Sphere };
  Kind kind = Kind::Box;
  Vec3 size = Vec3::Zero();  // Box
  double radius = 0.0;       // Cylinder, Sphere
  double length = 0.0;       // Cylinder
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 translation = Vec3::Zero();
};

// One convex static piece (a box, a cylinder, a door-frame box). The host puts
// its collision shape in a broadphase manager for culling and asks the shape
// for the exact closest surface point (FCL's narrowphase points are unreliable
// in penetration; see docs/architecture.md).
class StaticShape {
 public:
  virtual ~StaticShape();
  // Closest point on the surface; for a point inside, the nearest surface point.
  virtual Vec3 closest_point(const Vec3& p) const = 0;
  virtual bool contains(const Vec3& p) const = 0;
  // The primitive this shape is, or one enclosing it (the broadphase culls by its bounding box).
  virtual CollisionShape collision_shape() const = 0;
  // JSON object describing the shape for figures, e.g. {"shape":"box",...}.
  virtual std::string describe() const = 0;
};

// Signed distance from p to the shape's surface (negative inside), from the
// interface alone.
inline double signed_distance(const StaticShape& shape, const Vec3& p) {
  const double d = (p - shape.closest_point(p)).norm();
  return shape.contains(p) ? -d : d;
}

// A passage through a wall that a reference planner may be asked to use.
struct Opening {
  std::string tag;
  Vec3 center = Vec3::Zero();
  Vec3 normal = Vec3::UnitX();  // across the wall
  Vec3 width_axis = Vec3::UnitY();
  double width = 1.0;
  double height = 1.0;
  double wall_thickness = 0.1;
};

class ObstacleSource : public Plugin {
 public:
  static constexpr const char* kKind = "obstacle";
  virtual std::vector<std::shared_ptr<const StaticShape>> static_shapes() const { return {}; }
  virtual std::vector<Opening> openings() const { return {}; }
  // Dynamic obstacles (spheres that are not robots).
  virtual int dynamic_count() const { return 0; }
  // Writes the state of every dynamic obstacle at time t (out.size() == dynamic_count()).
  virtual void dynamic_states(double t, std::span<BetaPoint> out) const { (void)t, (void)out; }
  // JSON array of shape descriptions for figures (static and dynamic).
  virtual std::string describe() const { return "[]"; }
};

// The static obstacles of a scene, as the host holds them.
class World {
 public:
  virtual ~World();
  // Appends one beta-point (closest surface point) per shape whose surface is within `range` of p.
  virtual void static_points(const Vec3& p, double range, std::vector<BetaPoint>& out) const = 0;
  // Signed distance to the nearest static surface (negative inside a shape; +inf if none).
  virtual double clearance(const Vec3& p) const = 0;
  virtual const std::vector<std::shared_ptr<const StaticShape>>& shapes() const = 0;
  virtual const std::vector<Opening>& openings() const = 0;
  virtual Vec3 arena_min() const = 0;
  virtual Vec3 arena_max() const = 0;
};

}  // namespace gibbsflock
