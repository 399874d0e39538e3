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

#include "gibbsflock/bind.hpp"
#include "gibbsflock/geometry.hpp"
#include "gibbsflock/obstacle.hpp"

namespace gibbsflock {
namespace {

constexpr double kEps = 1e-9;  // [m] tolerance for "touching" in the checks

// One entry of a wall's `openings`, with its validated entry for fail() (the
// entries live as long as configure).
struct OpeningEntry {
  std::string tag;
  double y = 0.0, z = 0.0, width = 1.0, height = 1.0;
  const Params* where = nullptr;

  static const ParamBindings<OpeningEntry>& bindings() {
    const double inf = std::numeric_limits<double>::infinity();
    static const ParamBindings<OpeningEntry> b{
        {ParamSpec::string("tag", "", "name a reference planner uses to pick this opening (walls may share tags)")
             .make_required(),
         &OpeningEntry::tag},
        {ParamSpec::real("y", 0.0, "m", -inf, inf, "centre of the opening along the wall (y)").make_required().not_tunable(),
         &OpeningEntry::y},
        {ParamSpec::real("z", 0.0, "m", -inf, inf, "centre of the opening in height (z)").make_required().not_tunable(),
         &OpeningEntry::z},
        {ParamSpec::positive("width", 1.0, "m", "opening extent along y").not_tunable(), &OpeningEntry::width},
        {ParamSpec::positive("height", 1.0, "m", "opening extent along z").not_tunable(), &OpeningEntry::height},
    };
    return b;
  }
};

// One entry of `walls`, likewise.
struct WallEntry {
  double x = 0.0;
  std::vector<OpeningEntry> openings;
  const Params* where = nullptr;

  static const ParamBindings<WallEntry>& bindings() {
    const double inf = std::numeric_limits<double>::infinity();
    static const ParamBindings<WallEntry> b{
        {ParamSpec::real("x", 0.0, "m", -inf, inf, "position of the wall's mid-plane along x").make_required().not_tunable(),
         &WallEntry::x},
        {ParamSpec::records("openings", OpeningEntry::bindings().specs(),
                            "the wall's openings; their y ranges must not overlap"),
         [](WallEntry& w, const OpeningEntry& o, const Params& where) {
           w.openings.push_back(o);
           w.openings.back().where = &where;
         }},
    };
    return b;
  }
};

class DoorWalls final : public StaticShapeSource {
 public:
  static const ParamBindings<DoorWalls>& bindings() {
    static const ParamBindings<DoorWalls> b{
        {ParamSpec::positive("thickness", 0.1, "m", "wall thickness along x").not_tunable(), &DoorWalls::thickness_},
        {ParamSpec::positive("height", 2.5, "m", "wall height above the arena floor (at most the arena's height)")
             .not_tunable(),
         &DoorWalls::height_},
        {ParamSpec::records("walls", WallEntry::bindings().specs(), "walls normal to x spanning the arena's y range")
             .make_required(),
         [](DoorWalls& d, const WallEntry& w, const Params& where) {
           d.walls_.push_back(w);
           d.walls_.back().where = &where;
         }},
    };
    return b;
  }

  void configure(const Params& p, const BuildContext& ctx) override {
    const SceneInfo& scene = ctx.scene();
    walls_.clear();
    bindings().apply(p, *this);
    if (scene.arena_min.z() + height_ > scene.arena_max.z() + kEps)
      p.fail("height", "walls of height " + json_number(height_) + " m rise above the arena ceiling z = " +
                           json_number(scene.arena_max.z()));
    if (!(scene.arena_max.y() > scene.arena_min.y())) p.fail("walls", "the arena has an empty y range");
    for (const WallEntry& w : walls_) add_wall(w, scene);
    walls_.clear();  // they point into the parameters
  }

  std::vector<Opening> openings() const override { return openings_; }

 private:
  void add_wall(const WallEntry& w, const SceneInfo& scene) {
    const double thickness = thickness_;
    const double floor = scene.arena_min.z();
    const double top = floor + height_;
    const double y_lo = scene.arena_min.y(), y_hi = scene.arena_max.y();
    const double x = w.x;
    if (x - 0.5 * thickness < scene.arena_min.x() - kEps || x + 0.5 * thickness > scene.arena_max.x() + kEps)
      w.where->fail("x", "the wall at x = " + json_number(x) + " (thickness " + json_number(thickness) +
                             ") is outside the arena's x range [" + json_number(scene.arena_min.x()) + ", " +
                             json_number(scene.arena_max.x()) + "]");
    struct Hole {
      double lo, hi, z_lo, z_hi;
      const OpeningEntry* entry;
    };
    std::vector<Hole> holes;
    for (const OpeningEntry& o : w.openings) {
      const double y = o.y, z = o.z;
      const double hw = 0.5 * o.width, hh = 0.5 * o.height;
      if (y - hw < y_lo - kEps || y + hw > y_hi + kEps)
        o.where->fail("y", "the opening [" + json_number(y - hw) + ", " + json_number(y + hw) +
                               "] is outside its wall's y range [" + json_number(y_lo) + ", " + json_number(y_hi) + "]");
      if (z - hh < floor - kEps || z + hh > top + kEps)
        o.where->fail("z", "the opening [" + json_number(z - hh) + ", " + json_number(z + hh) +
                               "] is outside its wall's z range [" + json_number(floor) + ", " + json_number(top) + "]");
      holes.push_back({std::max(y - hw, y_lo), std::min(y + hw, y_hi), std::max(z - hh, floor), std::min(z + hh, top), &o});
      Opening op;
      op.tag = o.tag;
      op.center = Vec3(x, y, z);
      op.normal = Vec3::UnitX();
      op.width_axis = Vec3::UnitY();
      op.width = o.width;
      op.height = o.height;
      op.wall_thickness = thickness;
      openings_.push_back(op);
    }
    std::sort(holes.begin(), holes.end(), [](const Hole& a, const Hole& b) { return a.lo < b.lo; });
    for (size_t k = 1; k < holes.size(); ++k)
      if (holes[k].lo < holes[k - 1].hi - kEps)
        holes[k].entry->where->fail("y", "this opening overlaps opening '" + holes[k - 1].entry->tag +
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

  double thickness_ = 0.1;
  double height_ = 2.5;
  std::vector<WallEntry> walls_;  // during configure
  std::vector<Opening> openings_;
};

}  // namespace
}  // namespace gibbsflock

GIBBSFLOCK_PLUGIN(gibbsflock::DoorWalls, "door_walls",
                  "walls across the arena with rectangular openings, modelled as the boxes of their frames")
