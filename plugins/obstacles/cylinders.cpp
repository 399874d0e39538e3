// cylinders: static vertical cylinders (pillars).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

constexpr double kFar = 1.0e6;  // m: "unbounded" for heights, then clipped to the arena

class Cylinders final : public StaticShapeSource {
 public:
  static std::vector<ParamSpec> parameters() {
    // The defaults reach beyond any arena and are clipped to its floor and
    // ceiling, so "full height" is a real value that the effective
    // configuration writes out and that reads back to the same scene.
    std::vector<ParamSpec> cyl = {
        ParamSpec::vector("center", {}, 2, "m", "axis position [x, y]").make_required(),
        ParamSpec::positive("radius", 0.15, "m", "radius").make_required().not_tunable(),
        ParamSpec::real("z_min", -kFar, "m", -kFar, kFar, "bottom, clipped to the arena floor (default: the floor)").not_tunable(),
        ParamSpec::real("z_max", kFar, "m", -kFar, kFar, "top, clipped to the arena ceiling (default: the ceiling)").not_tunable(),
    };
    return {ParamSpec::records("cylinders", cyl, "vertical cylinders: {center: [x, y], radius, z_min?, z_max?}")};
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const SceneInfo& scene = ctx.scene();
    for (const Params& c : p.get_records("cylinders")) {
      const auto& xy = c.get_vector("center");
      const double z_min = std::max(c.get_double("z_min"), scene.arena_min.z());
      const double z_max = std::min(c.get_double("z_max"), scene.arena_max.z());
      if (!(z_max > z_min))
        c.fail("z_max", "the cylinder spans z = [" + json_number(z_min) + ", " + json_number(z_max) +
                            "] inside the arena: z_max must be above z_min and the cylinder must reach into the arena");
      shapes_.push_back(make_cylinder(Eigen::Vector2d(xy.at(0), xy.at(1)), c.get_double("radius"), z_min, z_max));
    }
  }
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Cylinders, "cylinders",
                  "static vertical cylinders {center: [x, y], radius, z_min, z_max} (z clipped to the arena)")
