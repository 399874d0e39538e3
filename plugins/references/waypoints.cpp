// waypoints: a reference moving at constant speed along a polyline from
// points[0] at t = 0, holding at the last point (v = 0) from end_time() on.
#include <vector>

#include "gibbsflock/path_reference.hpp"
#include "gibbsflock/reference.hpp"

namespace gibbsflock {
namespace {

class Waypoints final : public Reference {
 public:
  static std::vector<ParamSpec> parameters() {
    return {
        ParamSpec::positive("speed", 0.25, "m/s", "constant speed along the points (at most robot.v_max)"),
        ParamSpec::point_list("points", 3, "m", "the path [[x, y, z], ...], at least 1 point; starts at points[0]")
            .make_required(),
    };
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const double speed = p.get_double("speed");
    ConstantSpeedPath::check_speed(p, speed, ctx.scene().limits.v_max);
    const auto& pts = p.get_points("points");
    if (pts.empty()) p.fail("points", "a waypoints reference needs at least 1 point");
    path_ = ConstantSpeedPath(to_vec3_list(pts), speed);
  }

  ReferenceSample sample(double t) const override { return path_.sample(t); }
  double end_time() const override { return path_.end_time(); }

 private:
  ConstantSpeedPath path_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Waypoints, "waypoints",
                  "constant-speed reference along a polyline, holding at the last point")
