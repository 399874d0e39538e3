// boxes: static boxes, axis-aligned or rotated about z.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

class Boxes final : public StaticShapeSource {
 public:
  static std::vector<ParamSpec> parameters() {
    ParamSpec size = ParamSpec::vector("size", {}, 3, "m", "full extents [sx, sy, sz] in the box's frame, each > 0")
                         .make_required();
    size.lower = 0.0;
    size.lower_open = true;
    std::vector<ParamSpec> box = {
        ParamSpec::vector("center", {}, 3, "m", "centre [x, y, z]").make_required(),
        size,
        ParamSpec::real("yaw", 0.0, "rad", -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity(), "rotation about z (counter-clockwise seen from above)")
            .not_tunable(),
    };
    return {ParamSpec::records("boxes", box, "the boxes: {center, size, yaw}")};
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    (void)ctx;
    for (const Params& b : p.get_records("boxes")) {
      const Vec3 size = b.get_vec3("size");
      if (!(size.minCoeff() > 0.0)) b.fail("size", "every extent of a box must be > 0");
      shapes_.push_back(make_box(b.get_vec3("center"), size, b.get_double("yaw")));
    }
  }
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Boxes, "boxes", "static boxes {center, size, yaw}, rotated about z")
