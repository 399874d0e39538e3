// An obstacle source that breaks the contract kit's obstacle contracts on
// purpose (tests/contract/): one box at (5, 0, 1) of extents (1, 0.6, 0.8).
//   fault: closest_point - closest points 5 cm off the surface (obstacle.closest_points)
//          small_bounds  - a collision shape half the box's size, so the broadphase
//                          misses it (obstacle.world)
//          dynamic_nan   - one moving obstacle with a NaN position (obstacle.dynamic)
#include <cmath>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace {
using namespace gibbsflock;

class BrokenBox final : public StaticShape {
 public:
  BrokenBox(bool off_surface, bool small) : box_(Vec3(5, 0, 1), Vec3(1, 0.6, 0.8)), off_(off_surface), small_(small) {}
  Vec3 closest_point(const Vec3& p) const override {
    const Vec3 c = box_.closest_point(p);
    return off_ ? Vec3(c + Vec3(0.05, 0.0, 0.0)) : c;
  }
  bool contains(const Vec3& p) const override { return box_.contains(p); }
  CollisionShape collision_shape() const override {
    CollisionShape c = box_.collision_shape();
    if (small_) c.size *= 0.5;
    return c;
  }
  std::string describe() const override { return box_.describe(); }

 private:
  BoxShape box_;
  bool off_, small_;
};

struct BrokenObstacle : ObstacleSource {
  static std::vector<ParamSpec> parameters() {
    return {ParamSpec::choice("fault", "closest_point", {"closest_point", "small_bounds", "dynamic_nan"},
                              "which contract to break")};
  }
  void configure(const Params& p, const BuildContext&) override {
    const std::string f = p.get_string("fault");
    dynamic_nan = f == "dynamic_nan";
    shape = std::make_shared<const BrokenBox>(f == "closest_point", f == "small_bounds");
  }
  std::vector<std::shared_ptr<const StaticShape>> static_shapes() const override { return {shape}; }
  int dynamic_count() const override { return dynamic_nan ? 1 : 0; }
  void dynamic_states(double t, std::span<BetaPoint> out) const override {
    for (BetaPoint& b : out) {
      b.p = Vec3(std::nan(""), 0.0, 1.0 + 0.1 * t);
      b.v = Vec3::Zero();
      b.radius = 0.12;
      b.dynamic = true;
    }
  }
  std::shared_ptr<const StaticShape> shape;
  bool dynamic_nan = false;
};
}  // namespace

GIBBSFLOCK_PLUGIN(BrokenObstacle, "broken_obstacle", "test obstacle source that breaks the obstacle contracts on purpose")
