// waypoints: a reference moving at constant speed along a polyline from
// points[0] at t = 0, holding at the last point (v = 0) from end_time() on.
#include <cmath>
#include <string>
#include <vector>

#include "gibbsflock/geometry.hpp"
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
    speed_ = p.get_double("speed");
    const double v_max = ctx.scene().limits.v_max;
    if (speed_ > v_max)
      p.fail("speed", "the reference speed " + json_number(speed_) + " m/s exceeds robot.v_max = " +
                          json_number(v_max) + " m/s: the robots could not follow it");
    const auto& pts = p.get_points("points");
    if (pts.empty()) p.fail("points", "a waypoints reference needs at least 1 point");
    path_ = Polyline(to_vec3_list(pts), false);
    end_time_ = path_.length() / speed_;
  }

  ReferenceSample sample(double t) const override {
    ReferenceSample r;
    if (!(t >= 0.0)) {  // before the start (or NaN): at the first point, at rest
      r.p = path_.at(0.0).p;
      return r;
    }
    if (t >= end_time_) {
      r.p = path_.points().back();
      return r;
    }
    const PolylinePoint at = path_.at(speed_ * t);
    r.p = at.p;
    r.v = speed_ * at.tangent;
    return r;
  }

  double end_time() const override { return end_time_; }

 private:
  double speed_ = 0.25;
  double end_time_ = 0.0;
  Polyline path_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::Waypoints, "waypoints",
                  "constant-speed reference along a polyline, holding at the last point")
