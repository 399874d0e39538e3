#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "gibbsflock/static_world.hpp"

namespace gibbsflock {

namespace {

// What a broadphase query visits: every tree object whose AABB overlaps the
// query's, handed to `visit` with its shape index. No narrowphase; never stops early.
struct Visit {
  void (*visit)(void* self, int shape);
  void* self;
};

// The FCL object of a shape's collision primitive: FCL stays inside the host
// (the plugin API names no FCL type). The SDK's gibbsflock/fcl_shapes.hpp
// builds the same objects for plugins.
std::unique_ptr<fcl::CollisionObjectd> fcl_object(const CollisionShape& c) {
  std::shared_ptr<fcl::CollisionGeometryd> g;
  switch (c.kind) {
    case CollisionShape::Kind::Box: g = std::make_shared<fcl::Boxd>(c.size.x(), c.size.y(), c.size.z()); break;
    case CollisionShape::Kind::Cylinder: g = std::make_shared<fcl::Cylinderd>(c.radius, c.length); break;
    case CollisionShape::Kind::Sphere: g = std::make_shared<fcl::Sphered>(c.radius); break;
    default: throw std::invalid_argument("StaticWorld: unknown collision shape kind");
  }
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = c.rotation;
  tf.translation() = c.translation;
  return std::make_unique<fcl::CollisionObjectd>(g, tf);
}

bool visit_candidate(fcl::CollisionObjectd* tree_object, fcl::CollisionObjectd* query, void* cdata) {
  (void)query;
  auto* v = static_cast<Visit*>(cdata);
  v->visit(v->self, static_cast<int>(reinterpret_cast<intptr_t>(tree_object->getUserData())));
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
    auto obj = fcl_object(shapes_[k]->collision_shape());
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

template <class Fn>
void StaticWorld::broadphase(const Vec3& p, double range, Fn&& fn) const {
  if (shapes_.empty() || !(range >= 0.0) || !p.allFinite()) return;
  // The query sphere lives on the stack, its geometry held by a non-owning
  // (aliasing) shared_ptr: a query allocates nothing, and threads share no state.
  fcl::Sphered sphere(range);
  sphere.computeLocalAABB();
  fcl::CollisionObjectd query(std::shared_ptr<fcl::CollisionGeometryd>(std::shared_ptr<void>(), &sphere),
                              fcl::Transform3d(Eigen::Translation3d(p)));
  query.computeAABB();  // setTransform would not recompute it (FCL #40)
  using F = std::remove_reference_t<Fn>;
  Visit v{[](void* self, int k) { (*static_cast<F*>(self))(k); }, &fn};
  manager_->collide(&query, &v, &visit_candidate);
}

std::vector<int> StaticWorld::candidates(const Vec3& p, double range) const {
  std::vector<int> indices;
  broadphase(p, range, [&](int k) { indices.push_back(k); });
  std::sort(indices.begin(), indices.end());
  return indices;
}

void StaticWorld::static_points(const Vec3& p, double range, std::vector<BetaPoint>& out) const {
  const size_t first = out.size();
  broadphase(p, range, [&](int k) {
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
  });
  // The tree visits in its own order; the contract is shape-index order.
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
            [](const BetaPoint& a, const BetaPoint& b) { return a.source < b.source; });
}

double StaticWorld::clearance(const Vec3& p) const {
  // Exact over all shapes (scenes hold tens of shapes; no FCL signed distance: it
  // gives wrong points or depths in FCL 0.7, fcl issues #275, #403, #570).
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : shapes_) best = std::min(best, signed_distance(*s, p));
  return best;
}

}  // namespace gibbsflock
