// cylinders: static vertical cylinders (pillars).
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

class Cylinders final : public ObstacleSource {
 public:
  static std::vector<ParamSpec> parameters() {
    const double inf = std::numeric_limits<double>::infinity();
    // z_min / z_max: when absent (the declared default is not used), the arena floor / ceiling.
    std::vector<ParamSpec> cyl = {
        ParamSpec::vector("center", {}, 2, "m", "axis position [x, y]").make_required(),
        ParamSpec::positive("radius", 0.15, "m", "radius").make_required().not_tunable(),
        ParamSpec::real("z_min", 0.0, "m", -inf, inf, "bottom; when absent, the arena floor").not_tunable(),
        ParamSpec::real("z_max", 0.0, "m", -inf, inf, "top; when absent, the arena ceiling").not_tunable(),
    };
    return {ParamSpec::records("cylinders", cyl, "vertical cylinders: {center: [x, y], radius, z_min?, z_max?}")};
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const SceneInfo& scene = ctx.scene();
    for (const Params& c : p.get_records("cylinders")) {
      const auto& xy = c.get_vector("center");
      const double z_min = c.at("z_min").defaulted ? scene.arena_min.z() : c.get_double("z_min");
      const double z_max = c.at("z_max").defaulted ? scene.arena_max.z() : c.get_double("z_max");
      if (!(z_max > z_min))
        c.fail("z_max", "z_max = " + json_number(z_max) + " must be above z_min = " + json_number(z_min) +
                            (c.at("z_min").defaulted || c.at("z_max").defaulted ? " (an absent bound is the arena's)" : ""));
      shapes_.push_back(make_cylinder(Eigen::Vector2d(xy.at(0), xy.at(1)), c.get_double("radius"), z_min, z_max));
    }
  }

  std::vector<std::shared_ptr<const StaticShape>> static_shapes() const override { return shapes_; }
  std::string describe() const override { return describe_shapes(shapes_); }

 private:
  std::vector<std::shared_ptr<const StaticShape>> shapes_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Cylinders, "cylinders",
                  "static vertical cylinders {center: [x, y], radius, z_min, z_max} (z defaults: arena floor/ceiling)")
