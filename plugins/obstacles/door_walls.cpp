// door_walls: walls across the arena (normal to x) with rectangular openings,
// each wall modelled as the boxes of its frame so that the world gives one
// beta-point per box.
//
// A wall at x spans the arena's y range and rises from the arena floor to
// floor + height. Its y range is split at the opening edges: an interval
// without an opening is one full-height box; an interval with an opening gets
// a box below the opening and a box above it (empty ones are left out).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

constexpr double kEps = 1e-9;  // [m] tolerance for "touching" in the checks

class DoorWalls final : public StaticShapeSource {
 public:
  static std::vector<ParamSpec> parameters() {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<ParamSpec> opening = {
        ParamSpec::string("tag", "", "name a reference planner uses to pick this opening (walls may share tags)")
            .make_required(),
        ParamSpec::real("y", 0.0, "m", -inf, inf, "centre of the opening along the wall (y)").make_required().not_tunable(),
        ParamSpec::real("z", 0.0, "m", -inf, inf, "centre of the opening in height (z)").make_required().not_tunable(),
        ParamSpec::positive("width", 1.0, "m", "opening extent along y").not_tunable(),
        ParamSpec::positive("height", 1.0, "m", "opening extent along z").not_tunable(),
    };
    std::vector<ParamSpec> wall = {
        ParamSpec::real("x", 0.0, "m", -inf, inf, "position of the wall's mid-plane along x").make_required().not_tunable(),
        ParamSpec::records("openings", opening, "the wall's openings; their y ranges must not overlap"),
    };
    return {
        ParamSpec::positive("thickness", 0.1, "m", "wall thickness along x").not_tunable(),
        ParamSpec::positive("height", 2.5, "m", "wall height above the arena floor (at most the arena's height)")
            .not_tunable(),
        ParamSpec::records("walls", wall, "walls normal to x spanning the arena's y range").make_required(),
    };
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const SceneInfo& scene = ctx.scene();
    const double thickness = p.get_double("thickness");
    const double floor = scene.arena_min.z();
    const double top = floor + p.get_double("height");
    const double y_lo = scene.arena_min.y(), y_hi = scene.arena_max.y();
    if (top > scene.arena_max.z() + kEps)
      p.fail("height", "walls of height " + json_number(p.get_double("height")) + " m rise above the arena ceiling z = " +
                           json_number(scene.arena_max.z()));
    if (!(y_hi > y_lo)) p.fail("walls", "the arena has an empty y range");

    for (const Params& w : p.get_records("walls")) {
      const double x = w.get_double("x");
      if (x - 0.5 * thickness < scene.arena_min.x() - kEps || x + 0.5 * thickness > scene.arena_max.x() + kEps)
        w.fail("x", "the wall at x = " + json_number(x) + " (thickness " + json_number(thickness) +
                        ") is outside the arena's x range [" + json_number(scene.arena_min.x()) + ", " +
                        json_number(scene.arena_max.x()) + "]");

      struct Hole {
        double lo, hi, z_lo, z_hi;
        const Params* params;
      };
      std::vector<Hole> holes;
      for (const Params& o : w.get_records("openings")) {
        const double y = o.get_double("y"), z = o.get_double("z");
        const double hw = 0.5 * o.get_double("width"), hh = 0.5 * o.get_double("height");
        if (y - hw < y_lo - kEps || y + hw > y_hi + kEps)
          o.fail("y", "the opening [" + json_number(y - hw) + ", " + json_number(y + hw) +
                          "] is outside its wall's y range [" + json_number(y_lo) + ", " + json_number(y_hi) + "]");
        if (z - hh < floor - kEps || z + hh > top + kEps)
          o.fail("z", "the opening [" + json_number(z - hh) + ", " + json_number(z + hh) +
                          "] is outside its wall's z range [" + json_number(floor) + ", " + json_number(top) + "]");
        holes.push_back({std::max(y - hw, y_lo), std::min(y + hw, y_hi), std::max(z - hh, floor),
                         std::min(z + hh, top), &o});
        Opening op;
        op.tag = o.get_string("tag");
        op.center = Vec3(x, y, z);
        op.normal = Vec3::UnitX();
        op.width_axis = Vec3::UnitY();
        op.width = o.get_double("width");
        op.height = o.get_double("height");
        op.wall_thickness = thickness;
        openings_.push_back(op);
      }
      std::sort(holes.begin(), holes.end(), [](const Hole& a, const Hole& b) { return a.lo < b.lo; });
      for (size_t k = 1; k < holes.size(); ++k)
        if (holes[k].lo < holes[k - 1].hi - kEps)
          holes[k].params->fail("y", "this opening overlaps opening '" + holes[k - 1].params->get_string("tag") +
                                         "' of the same wall along y");

      // The frame: walk the y range, one full box between openings, below + above at each one.
      auto add = [&](double ya, double yb, double za, double zb) {
        if (yb - ya <= kEps || zb - za <= kEps) return;  // empty piece
        shapes_.push_back(make_box(Vec3(x, 0.5 * (ya + yb), 0.5 * (za + zb)), Vec3(thickness, yb - ya, zb - za)));
      };
      double y = y_lo;
      for (const Hole& h : holes) {
        add(y, h.lo, floor, top);
        add(h.lo, h.hi, floor, h.z_lo);
        add(h.lo, h.hi, h.z_hi, top);
        y = h.hi;
      }
      add(y, y_hi, floor, top);
    }
  }

  std::vector<Opening> openings() const override { return openings_; }

 private:
  std::vector<Opening> openings_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::DoorWalls, "door_walls",
                  "walls across the arena with rectangular openings, modelled as the boxes of their frames")
