// moving_spheres: dynamic obstacles that are not robots. Each sphere moves at
// constant speed along its waypoints; with loop it returns to the first
// waypoint and cycles, otherwise it stops at the last one (v = 0).
#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/bind.hpp"
#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

// One entry of `spheres`.
struct SphereEntry {
  double radius = 0.12;
  double speed = 0.2;
  bool loop = false;
  std::vector<Vec3> waypoints;

  static const ParamBindings<SphereEntry>& bindings() {
    static const ParamBindings<SphereEntry> b{
        {ParamSpec::positive("radius", 0.12, "m", "sphere radius (r_beta)").make_required().not_tunable(),
         &SphereEntry::radius},
        {ParamSpec::positive("speed", 0.2, "m/s", "constant speed along the waypoints").make_required().not_tunable(),
         &SphereEntry::speed},
        {ParamSpec::boolean("loop", false, "close the path back to the first waypoint and cycle; else stop at the last"),
         &SphereEntry::loop},
        {ParamSpec::point_list("waypoints", 3, "m", "path [[x, y, z], ...], at least 2 points, starting at t = 0")
             .make_required(),
         &SphereEntry::waypoints},
    };
    return b;
  }
};

class MovingSpheres final : public ObstacleSource {
 public:
  static const ParamBindings<MovingSpheres>& bindings() {
    static const ParamBindings<MovingSpheres> b{
        {ParamSpec::records("spheres", SphereEntry::bindings().specs(), "moving spheres: {radius, speed, loop, waypoints}"),
         &MovingSpheres::add},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext&) override { bindings().apply(p, *this); }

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
  void add(const SphereEntry& e, const Params& where) {
    if (e.waypoints.size() < 2) where.fail("waypoints", "a moving sphere needs at least 2 waypoints");
    Sphere sp;
    sp.radius = e.radius;
    sp.speed = e.speed;
    sp.path = Polyline(e.waypoints, e.loop);
    if (!(sp.path.length() > 0.0)) where.fail("waypoints", "the waypoints of a moving sphere are all the same point");
    spheres_.push_back(std::move(sp));
  }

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
