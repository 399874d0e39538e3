#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "gibbsflock/static_world.hpp"

namespace gibbsflock {

namespace {

struct CandidateData {
  std::vector<int>* indices;
};

// Broadphase only: records the shape index of every tree object whose AABB
// overlaps the query's AABB. No narrowphase; never stops early.
bool record_candidate(fcl::CollisionObjectd* tree_object, fcl::CollisionObjectd* query, void* cdata) {
  (void)query;
  auto* data = static_cast<CandidateData*>(cdata);
  data->indices->push_back(static_cast<int>(reinterpret_cast<intptr_t>(tree_object->getUserData())));
  return false;
}

}  // namespace

StaticWorld::StaticWorld(std::vector<std::shared_ptr<const StaticShape>> shapes, std::vector<Opening> openings,
                         const Vec3& arena_min, const Vec3& arena_max)
    : shapes_(std::move(shapes)),
      openings_(std::move(openings)),
      arena_min_(arena_min),
      arena_max_(arena_max),
      manager_(std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>()) {
  objects_.reserve(shapes_.size());
  std::vector<fcl::CollisionObjectd*> raw;
  raw.reserve(shapes_.size());
  for (size_t k = 0; k < shapes_.size(); ++k) {
    if (!shapes_[k]) throw std::invalid_argument("StaticWorld: null shape");
    auto obj = std::make_unique<fcl::CollisionObjectd>(shapes_[k]->geometry(), shapes_[k]->pose());
    obj->computeAABB();  // the constructor does it too; explicit, as setTransform would not
    obj->setUserData(reinterpret_cast<void*>(static_cast<intptr_t>(k)));
    raw.push_back(obj.get());
    objects_.push_back(std::move(obj));
  }
  if (!raw.empty()) {
    manager_->registerObjects(raw);
    manager_->setup();
  }
}

StaticWorld::~StaticWorld() = default;

namespace {
// One query sphere per thread, reused: the step loop must not allocate, and
// concurrent calls must share nothing mutable.
fcl::CollisionObjectd& query_object(const Vec3& p, double range) {
  thread_local std::shared_ptr<fcl::Sphered> sphere = std::make_shared<fcl::Sphered>(1.0);
  thread_local fcl::CollisionObjectd query(sphere, fcl::Transform3d::Identity());
  if (sphere->radius != range) {
    sphere->radius = range;
    sphere->computeLocalAABB();
  }
  query.setTransform(fcl::Transform3d(Eigen::Translation3d(p)));
  query.computeAABB();  // setTransform does not recompute it (FCL #40)
  return query;
}
}  // namespace

void StaticWorld::candidates_into(const Vec3& p, double range, std::vector<int>& indices) const {
  indices.clear();
  if (shapes_.empty() || !(range >= 0.0) || !p.allFinite()) return;
  CandidateData data{&indices};
  manager_->collide(&query_object(p, range), &data, &record_candidate);
  std::sort(indices.begin(), indices.end());
}

std::vector<int> StaticWorld::candidates(const Vec3& p, double range) const {
  std::vector<int> indices;
  candidates_into(p, range, indices);
  return indices;
}

void StaticWorld::static_points(const Vec3& p, double range, std::vector<BetaPoint>& out) const {
  thread_local std::vector<int> indices;
  candidates_into(p, range, indices);
  for (int k : indices) {
    const Vec3 c = shapes_[static_cast<size_t>(k)]->closest_point(p);
    if ((p - c).norm() <= range) {
      BetaPoint b;
      b.p = c;
      b.v = Vec3::Zero();
      b.radius = 0.0;
      b.dynamic = false;
      b.source = k;
      out.push_back(b);
    }
  }
}

double StaticWorld::clearance(const Vec3& p) const {
  // Exact over all shapes (scenes hold tens of shapes; no FCL signed distance, see
  // research/framework.md section 4).
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : shapes_) best = std::min(best, signed_distance(*s, p));
  return best;
}

}  // namespace gibbsflock
