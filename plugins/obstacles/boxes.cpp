// boxes: static boxes, axis-aligned or rotated about z.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

// One entry of `boxes`.
struct Box {
  Vec3 center = Vec3::Zero();
  Vec3 size = Vec3::Zero();
  double yaw = 0.0;

  static const ParamBindings<Box>& bindings() {
    const double inf = std::numeric_limits<double>::infinity();
    auto size = ParamSpec::vector("size", {}, 3, "m", "full extents [sx, sy, sz] in the box's frame, each > 0")
                    .make_required();
    size.lower = 0.0;
    size.lower_open = true;
    static const ParamBindings<Box> b{
        {ParamSpec::vector("center", {}, 3, "m", "centre [x, y, z]").make_required(), &Box::center},
        {size, &Box::size},
        {ParamSpec::real("yaw", 0.0, "rad", -inf, inf, "rotation about z (counter-clockwise seen from above)")
             .not_tunable(),
         &Box::yaw},
    };
    return b;
  }
};

class Boxes final : public StaticShapeSource {
 public:
  static const ParamBindings<Boxes>& bindings() {
    static const ParamBindings<Boxes> b{
        {ParamSpec::records("boxes", Box::bindings().specs(), "the boxes: {center, size, yaw}"), &Boxes::add},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }

 private:
  void add(const Box& box, const Params& where) {
    if (!(box.size.minCoeff() > 0.0)) where.fail("size", "every extent of a box must be > 0");
    shapes_.push_back(make_box(box.center, box.size, box.yaw));
  }
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Boxes, "boxes", "static boxes {center, size, yaw}, rotated about z")
