// FCL objects of a CollisionShape, for plugins that run their own collision
// checks (the ompl reference planner). Header-only, and the only SDK header
// that includes FCL: a target including it links `fcl` itself
// (find_package(fcl 0.7); target_link_libraries(... fcl)). The plugin API
// (gibbsflock/obstacle.hpp) names no FCL type.
//
// The host builds its broadphase from the same primitives with the same
// constructors (framework/src/world.cpp), so a plugin's FCL objects have the
// bounding boxes the host culls with.
#pragma once
#include <fcl/geometry/collision_geometry.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/geometry.h>

#include <memory>
#include <stdexcept>

#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {

// The primitive as an FCL geometry (a new object on every call).
inline std::shared_ptr<fcl::CollisionGeometryd> fcl_geometry(const CollisionShape& c) {
  switch (c.kind) {
    case CollisionShape::Kind::Box: return std::make_shared<fcl::Boxd>(c.size.x(), c.size.y(), c.size.z());
    case CollisionShape::Kind::Cylinder: return std::make_shared<fcl::Cylinderd>(c.radius, c.length);
    case CollisionShape::Kind::Sphere: return std::make_shared<fcl::Sphered>(c.radius);
  }
  throw std::invalid_argument("fcl_geometry: unknown CollisionShape kind");
}

// The primitive's pose as an FCL transform.
inline fcl::Transform3d fcl_transform(const CollisionShape& c) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = c.rotation;
  tf.translation() = c.translation;
  return tf;
}

}  // namespace gibbsflock
