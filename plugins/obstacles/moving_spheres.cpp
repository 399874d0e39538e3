// moving_spheres: dynamic obstacles that are not robots. Each sphere moves at
// constant speed along its waypoints; with loop it returns to the first
// waypoint and cycles, otherwise it stops at the last one (v = 0).
#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

class MovingSpheres final : public ObstacleSource {
 public:
  static std::vector<ParamSpec> parameters() {
    std::vector<ParamSpec> sphere = {
        ParamSpec::positive("radius", 0.12, "m", "sphere radius (r_beta)").make_required().not_tunable(),
        ParamSpec::positive("speed", 0.2, "m/s", "constant speed along the waypoints").make_required().not_tunable(),
        ParamSpec::boolean("loop", false, "close the path back to the first waypoint and cycle; else stop at the last"),
        ParamSpec::point_list("waypoints", 3, "m", "path [[x, y, z], ...], at least 2 points, starting at t = 0")
            .make_required(),
    };
    return {ParamSpec::records("spheres", sphere, "moving spheres: {radius, speed, loop, waypoints}")};
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    (void)ctx;
    for (const Params& s : p.get_records("spheres")) {
      const auto& pts = s.get_points("waypoints");
      if (pts.size() < 2) s.fail("waypoints", "a moving sphere needs at least 2 waypoints");
      Sphere sp;
      sp.radius = s.get_double("radius");
      sp.speed = s.get_double("speed");
      sp.path = Polyline(to_vec3_list(pts), s.get_bool("loop"));
      if (!(sp.path.length() > 0.0)) s.fail("waypoints", "the waypoints of a moving sphere are all the same point");
      spheres_.push_back(std::move(sp));
    }
  }

  int dynamic_count() const override { return static_cast<int>(spheres_.size()); }

  void dynamic_states(double t, std::span<BetaPoint> out) const override {
    const size_t n = std::min(out.size(), spheres_.size());
    for (size_t k = 0; k < n; ++k) {
      const Sphere& s = spheres_[k];
      const PolylinePoint at = s.path.at(s.speed * std::max(t, 0.0));
      BetaPoint& b = out[k];
      b.p = at.p;
      b.v = t < 0.0 ? Vec3::Zero() : Vec3(s.speed * at.tangent);
      b.radius = s.radius;
      b.dynamic = true;
      b.source = static_cast<int32_t>(k);  // the sphere's index in this source
    }
  }

  std::string describe() const override {
    std::string out = "[";
    for (size_t k = 0; k < spheres_.size(); ++k) {
      const Sphere& s = spheres_[k];
      if (k) out += ",";
      out += "{\"shape\":\"moving_sphere\",\"radius\":" + json_number(s.radius) + ",\"speed\":" +
             json_number(s.speed) + ",\"loop\":" + (s.path.closed() ? "true" : "false") + ",\"waypoints\":[";
      // points() repeats the first point at the end when closed; list the user's points.
      const auto& pts = s.path.points();
      const size_t m = s.path.closed() ? pts.size() - 1 : pts.size();
      for (size_t j = 0; j < m; ++j) {
        if (j) out += ",";
        out += json_vector(pts[j]);
      }
      out += "]}";
    }
    return out + "]";
  }

 private:
  struct Sphere {
    double radius = 0.0;
    double speed = 0.0;
    Polyline path;
  };
  std::vector<Sphere> spheres_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::MovingSpheres, "moving_spheres",
                  "dynamic spheres moving at constant speed along waypoints (optionally looping)")
