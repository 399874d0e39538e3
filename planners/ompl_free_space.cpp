// The free space of the `ompl` reference's centre and OMPL's view of it: state
// validity through FCL, motions by conservative advancement on the exact
// distance to the shapes (each step at most the slack of the point it starts
// from, never shorter than kMinStep, so nothing tunnels through a wall).
#include <ompl/base/MotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <utility>

#include "gibbsflock/fcl_shapes.hpp"
#include "ompl_planning.hpp"

namespace gibbsflock::ompl_planner {

namespace ob = ompl::base;

Vec3 to_vec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return Vec3(r->values[0], r->values[1], r->values[2]);
}
void set_state(ob::State* s, const Vec3& p) {
  auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  for (int a = 0; a < 3; ++a) r->values[a] = p[a];
}

namespace {

bool on_contact(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  bool* hit = static_cast<bool*>(data);
  if (*hit) return true;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(o1, o2, request, result);
  *hit = result.isCollision();
  return *hit;  // stop at the first contact
}

class SweptSphereValidator final : public ob::MotionValidator {
 public:
  SweptSphereValidator(ob::SpaceInformation* si, const FreeSpace& free) : ob::MotionValidator(si), free_(free) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = free_.state_free(to_vec(s2)) && free_.free_fraction(to_vec(s1), to_vec(s2)) >= 1.0;
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const Vec3 a = to_vec(s1), b = to_vec(s2);
    double f = free_.free_fraction(a, b);
    bool ok = f >= 1.0 && free_.state_free(b);
    if (!ok) {
      if (f >= 1.0) f = std::max(0.0, 1.0 - kMinStep / std::max((b - a).norm(), kMinStep));  // only b failed
      last_valid.second = f;
      if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, f, last_valid.first);
    }
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

 private:
  const FreeSpace& free_;
};

}  // namespace

FreeSpace::FreeSpace(const World& world, double clearance, const Vec3& lo, const Vec3& hi)
    : world_(world), clearance_(clearance), lo_(lo), hi_(hi) {
  objects_.reserve(world.shapes().size());
  std::vector<fcl::CollisionObjectd*> raw;
  for (const auto& s : world.shapes()) {
    const CollisionShape c = s->collision_shape();
    objects_.push_back(std::make_unique<fcl::CollisionObjectd>(fcl_geometry(c), fcl_transform(c)));
    objects_.back()->computeAABB();
    raw.push_back(objects_.back().get());
  }
  if (!raw.empty()) {
    manager_.registerObjects(raw);
    manager_.setup();
  }
  query_ = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(std::max(clearance - kTolerance, 1e-9)));
}

bool FreeSpace::state_free(const Vec3& p) const {
  if (!p.allFinite() || !inside(p)) return false;
  if (objects_.empty()) return true;
  query_->setTranslation(p);
  query_->computeAABB();
  bool hit = false;
  manager_.collide(query_.get(), &hit, &on_contact);
  return !hit;
}

double FreeSpace::free_fraction(const Vec3& a, const Vec3& b) const {
  const double length = (b - a).norm();
  if (!(length > 0.0)) return slack(a) >= -kTolerance ? 1.0 : 0.0;
  double s = 0.0, last_ok = 0.0;
  while (true) {
    const Vec3 p = a + (s / length) * (b - a);
    const double sl = slack(p);
    if (!(sl >= -kTolerance)) return last_ok / length;
    last_ok = s;
    if (s >= length) return 1.0;
    s = std::min(length, s + std::max(sl, kMinStep));
  }
}

bool FreeSpace::path_free(const std::vector<Vec3>& pts) const {
  if (pts.empty()) return false;
  if (!state_free(pts[0])) return false;
  for (size_t k = 1; k < pts.size(); ++k)
    if (!state_free(pts[k]) || free_fraction(pts[k - 1], pts[k]) < 1.0) return false;
  return true;
}

ob::SpaceInformationPtr make_space(const FreeSpace& free, const SceneInfo& scene) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int a = 0; a < 3; ++a) {
    bounds.setLow(a, scene.arena_min[a]);
    bounds.setHigh(a, scene.arena_max[a]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&free](const ob::State* s) { return free.state_free(to_vec(s)); });
  si->setMotionValidator(std::make_shared<SweptSphereValidator>(si.get(), free));
  // Not used by our motion validator, but by anything that interpolates by resolution: 2 cm steps.
  si->setStateValidityCheckingResolution(std::min(1.0, 0.02 / space->getMaximumExtent()));
  si->setup();
  return si;
}

}  // namespace gibbsflock::ompl_planner
