// waypoints: a reference moving at constant speed along a polyline from
// points[0] at t = 0, holding at the last point (v = 0) from end_time() on.
#include <utility>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/path_reference.hpp"
#include "gibbsflock/reference.hpp"

namespace gibbsflock {
namespace {

class Waypoints final : public Reference {
 public:
  static const ParamBindings<Waypoints>& bindings() {
    static const ParamBindings<Waypoints> b{
        {ParamSpec::positive("speed", 0.25, "m/s", "constant speed along the points (at most robot.v_max)"),
         &Waypoints::speed_},
        {ParamSpec::point_list("points", 3, "m", "the path [[x, y, z], ...], at least 1 point; starts at points[0]")
             .make_required(),
         &Waypoints::points_},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    bindings().apply(p, *this);
    ConstantSpeedPath::check_speed(p, speed_, ctx.scene().limits.v_max);
    if (points_.empty()) p.fail("points", "a waypoints reference needs at least 1 point");
    path_ = ConstantSpeedPath(std::move(points_), speed_);
  }

  ReferenceSample sample(double t) const override { return path_.sample(t); }
  double end_time() const override { return path_.end_time(); }

 private:
  double speed_ = 0.25;
  std::vector<Vec3> points_;  // until configure hands them to path_
  ConstantSpeedPath path_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Waypoints, "waypoints",
                  "constant-speed reference along a polyline, holding at the last point")
