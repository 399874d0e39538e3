// cylinders: static vertical cylinders (pillars).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

constexpr double kFar = 1.0e6;  // m: "unbounded" for heights, then clipped to the arena

// One entry of `cylinders`. The height defaults reach beyond any arena and are
// clipped to its floor and ceiling, so "full height" is a real value that the
// effective configuration writes out and that reads back to the same scene.
struct Cylinder {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.15;
  double z_min = -kFar, z_max = kFar;

  static const ParamBindings<Cylinder>& bindings() {
    static const ParamBindings<Cylinder> b{
        {ParamSpec::vector("center", {}, 2, "m", "axis position [x, y]").make_required(), &Cylinder::center},
        {ParamSpec::positive("radius", 0.15, "m", "radius").make_required().not_tunable(), &Cylinder::radius},
        {ParamSpec::real("z_min", -kFar, "m", -kFar, kFar, "bottom, clipped to the arena floor (default: the floor)")
             .not_tunable(),
         &Cylinder::z_min},
        {ParamSpec::real("z_max", kFar, "m", -kFar, kFar, "top, clipped to the arena ceiling (default: the ceiling)")
             .not_tunable(),
         &Cylinder::z_max},
    };
    return b;
  }
};

class Cylinders final : public StaticShapeSource {
 public:
  static const ParamBindings<Cylinders>& bindings() {
    static const ParamBindings<Cylinders> b{
        {ParamSpec::records("cylinders", Cylinder::bindings().specs(),
                            "vertical cylinders: {center: [x, y], radius, z_min?, z_max?}"),
         &Cylinders::add},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override { bindings().apply(p, *this, ctx); }

 private:
  void add(const Cylinder& c, const Params& where, const BuildContext& ctx) {
    const SceneInfo& scene = ctx.scene();
    const double z_min = std::max(c.z_min, scene.arena_min.z());
    const double z_max = std::min(c.z_max, scene.arena_max.z());
    if (!(z_max > z_min))
      where.fail("z_max", "the cylinder spans z = [" + json_number(z_min) + ", " + json_number(z_max) +
                              "] inside the arena: z_max must be above z_min and the cylinder must reach into the arena");
    shapes_.push_back(make_cylinder(c.center, c.radius, z_min, z_max));
  }
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Cylinders, "cylinders",
                  "static vertical cylinders {center: [x, y], radius, z_min, z_max} (z clipped to the arena)")
