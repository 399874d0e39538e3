// A reference moving at constant speed along an open polyline from its first
// point at t = 0, holding at the last point (v = 0) from end_time() on: what
// the references `waypoints` and `ompl` follow once they have their points.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/params.hpp"

namespace gibbsflock {

class ConstantSpeedPath {
 public:
  ConstantSpeedPath() = default;
  ConstantSpeedPath(std::vector<Vec3> points, double speed)
      : path_(std::move(points), false), speed_(speed), end_time_(path_.length() / speed) {}

  // Fails the entry's `speed` when the robots could not follow it.
  static void check_speed(const Params& p, double speed, double v_max) {
    if (speed > v_max)
      p.fail("speed", "the reference speed " + json_number(speed) + " m/s exceeds robot.v_max = " +
                          json_number(v_max) + " m/s: the robots could not follow it");
  }

  ReferenceSample sample(double t) const {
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

  double end_time() const { return end_time_; }
  double length() const { return path_.length(); }

 private:
  Polyline path_;
  double speed_ = 0.25;
  double end_time_ = 0.0;
};

}  // namespace gibbsflock
