// The host's static world: the static shapes of every obstacle source, put in
// an FCL dynamic AABB tree for culling, with exact analytic closest points.
#pragma once
#include <memory>
#include <vector>

#include "gibbsflock/obstacle.hpp"

namespace fcl {
template <typename S>
class DynamicAABBTreeCollisionManager;
template <typename S>
class CollisionObject;
}  // namespace fcl

namespace gibbsflock {

class StaticWorld final : public World {
 public:
  StaticWorld(std::vector<std::shared_ptr<const StaticShape>> shapes, std::vector<Opening> openings,
              const Vec3& arena_min, const Vec3& arena_max);
  ~StaticWorld() override;
  StaticWorld(const StaticWorld&) = delete;
  StaticWorld& operator=(const StaticWorld&) = delete;

  // One beta-point per shape whose surface is within `range` of p (‖p − closest‖ ≤ range),
  // in shape-index order: p = closest surface point, v = 0, radius = 0, dynamic = false,
  // source = index of the shape in shapes(). Safe to call from several threads at once.
  // A point deep inside a shape (farther than `range` from its surface) does not see it.
  void static_points(const Vec3& p, double range, std::vector<BetaPoint>& out) const override;
  // Signed distance to the nearest surface: negative inside a shape, +inf without shapes.
  double clearance(const Vec3& p) const override;
  const std::vector<std::shared_ptr<const StaticShape>>& shapes() const override { return shapes_; }
  const std::vector<Opening>& openings() const override { return openings_; }
  Vec3 arena_min() const override { return arena_min_; }
  Vec3 arena_max() const override { return arena_max_; }

  // The shape indices whose FCL AABB overlaps the cube of half-side `range` around p
  // (the broadphase candidates, before the exact distance test), sorted.
  std::vector<int> candidates(const Vec3& p, double range) const;

 private:
  // Calls fn(shape index) for every broadphase candidate, in the tree's order.
  template <class Fn>
  void broadphase(const Vec3& p, double range, Fn&& fn) const;
  std::vector<std::shared_ptr<const StaticShape>> shapes_;
  std::vector<Opening> openings_;
  Vec3 arena_min_, arena_max_;
  std::vector<std::unique_ptr<fcl::CollisionObject<double>>> objects_;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManager<double>> manager_;
};

}  // namespace gibbsflock
