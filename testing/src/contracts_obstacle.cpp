// The obstacle sources' contracts (contracts.hpp): closest points and the
// static world against brute force over a grid, and dynamic obstacles.
#include <algorithm>
#include <array>
#include <bit>
#include <memory>

#include "contract_support.hpp"
#include "gibbsflock/static_world.hpp"

namespace gibbsflock::testing {

using namespace internal;

namespace {

// The primitive's box in its own frame: half extents, rotation and centre.
struct LocalBox {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 center = Vec3::Zero();
  Vec3 half = Vec3::Zero();
  Vec3 world(const Vec3& q) const { return rotation * q + center; }
};

bool local_box(const CollisionShape& c, LocalBox& box, std::string& why) {
  switch (c.kind) {
    case CollisionShape::Kind::Box: box.half = 0.5 * c.size; break;
    case CollisionShape::Kind::Cylinder: box.half = Vec3(c.radius, c.radius, 0.5 * c.length); break;
    case CollisionShape::Kind::Sphere: box.half = Vec3::Constant(c.radius); break;
    default: why = "collision_shape() has an unknown kind"; return false;
  }
  box.rotation = c.rotation;
  box.center = c.translation;
  if (!box.half.allFinite() || !(box.half.minCoeff() > 0.0) || !c.rotation.allFinite() || !c.translation.allFinite()) {
    why = "collision_shape() is degenerate (half extents " + vec(box.half) + ", centre " + vec(c.translation) + ")";
    return false;
  }
  return true;
}

// A grid over the primitive's box and two cells around it, split by contains().
struct ShapeGrid {
  std::vector<Vec3> inside, outside;
  double resolution = 0.0;  // a cell's diagonal: no surface point is farther from a grid point of its side
};

ShapeGrid classify_once(const StaticShape& shape, const LocalBox& box, bool* outer_inside) {
  constexpr double kPoints = 20000.0;
  const double volume = 8.0 * box.half.prod();
  const double cell = std::cbrt(volume / kPoints);
  std::array<int, 3> n{};
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    n[static_cast<size_t>(a)] = std::clamp(static_cast<int>(std::lround(2.0 * box.half[a] / cell)), 6, 60);
    g[a] = 2.0 * box.half[a] / n[static_cast<size_t>(a)];
  }
  ShapeGrid grid;
  grid.resolution = g.norm();
  *outer_inside = false;
  for (int i = 0; i < n[0] + 4; ++i)
    for (int j = 0; j < n[1] + 4; ++j)
      for (int k = 0; k < n[2] + 4; ++k) {
        const Vec3 q(-box.half.x() + (i - 1.5) * g.x(), -box.half.y() + (j - 1.5) * g.y(),
                     -box.half.z() + (k - 1.5) * g.z());
        const Vec3 w = box.world(q);
        const bool in = shape.contains(w);
        (in ? grid.inside : grid.outside).push_back(w);
        const bool outer = i == 0 || j == 0 || k == 0 || i == n[0] + 3 || j == n[1] + 3 || k == n[2] + 3;
        if (in && outer) *outer_inside = true;
      }
  return grid;
}

// Starts from the collision shape's box and grows it while the grid's outer
// layer has inside points, so that the brute force does not trust collision_shape().
ShapeGrid classify(const StaticShape& shape, LocalBox box) {
  bool outer_inside = false;
  ShapeGrid grid = classify_once(shape, box, &outer_inside);
  for (int k = 0; k < 6 && outer_inside; ++k) {
    box.half *= 2.0;
    grid = classify_once(shape, box, &outer_inside);
  }
  return grid;
}

double nearest(const std::vector<Vec3>& pts, const Vec3& p) {
  double best = kInf;
  for (const Vec3& q : pts) best = std::min(best, (p - q).squaredNorm());
  return std::sqrt(best);
}

// A point of the primitive's box grown by half its size plus `margin`.
Vec3 around(RandomInputs& rnd, const LocalBox& box, double margin) {
  Vec3 q;
  for (int a = 0; a < 3; ++a) {
    const double r = 1.5 * box.half[a] + margin;
    q[a] = rnd.uniform(-r, r);
  }
  return box.world(q);
}

}  // namespace

Findings obstacle_closest_points(const ObstacleSource& src, const ContractOptions& o) {
  Findings f("obstacle.closest_points");
  std::vector<std::shared_ptr<const StaticShape>> shapes;
  guarded(f, "static_shapes()", [&] { shapes = src.static_shapes(); });
  if (shapes.empty() && f.ok()) {
    f.skipped = "no static shapes with these parameters";
    return f;
  }
  RandomInputs rnd(o.seed + 6);
  for (size_t k = 0; k < shapes.size(); ++k) {
    const std::string name = "shape " + std::to_string(k);
    if (!shapes[k]) {
      f.expect(false, [&] { return name + " is null"; });
      continue;
    }
    const StaticShape& shape = *shapes[k];
    guarded(f, name, [&] {
      LocalBox box;
      std::string why;
      const bool have_box = local_box(shape.collision_shape(), box, why);
      f.expect(have_box, [&] { return name + ": " + why; });
      if (!have_box) return;
      const ShapeGrid grid = classify(shape, box);
      f.expect(!grid.inside.empty(), [&] {
        return name + ": no point of a grid over its collision shape is inside it (contains() is always false?)";
      });
      if (grid.inside.empty()) return;
      const double eps = 1e-7 * std::max(1.0, box.half.maxCoeff());
      for (int q = 0; q < o.trials; ++q) {
        const Vec3 p = around(rnd, box, 0.1);
        const Vec3 c = shape.closest_point(p);
        const bool in = shape.contains(p);
        const double d = signed_distance(shape, p);
        const std::string at = name + " at p = " + vec(p) + (in ? " (inside)" : " (outside)");
        f.expect(c.allFinite() && std::isfinite(d), [&] { return at + ": closest point " + vec(c); });
        if (!c.allFinite()) continue;
        const double dist = (p - c).norm();
        if (dist > 1e-9) {
          const Vec3 n = in ? Vec3((c - p) / dist) : Vec3((p - c) / dist);  // outward at c
          const bool on_surface = shape.contains(c - eps * n) && !shape.contains(c + eps * n);
          f.expect(on_surface, [&] {
            return at + ": the closest point " + vec(c) + " is not on the surface (contains() just inside: " +
                   (shape.contains(c - eps * n) ? "true" : "false") + ", just outside: " +
                   (shape.contains(c + eps * n) ? "true" : "false") + ")";
          });
        }
        const double brute = nearest(in ? grid.outside : grid.inside, p);
        const double slack = 1e-9 * std::max(1.0, brute);
        f.expect(std::abs(d) <= brute + slack && std::abs(d) >= brute - grid.resolution - slack, [&] {
          return at + ": signed distance " + num(d) + ", but the nearest grid point " +
                 (in ? "outside" : "inside") + " is " + num(brute) + " away (grid resolution " +
                 num(grid.resolution) + ")";
        });
      }
    });
  }
  return f;
}

Findings obstacle_world(const ObstacleSource& src, const SceneInfo& scene, const ContractOptions& o) {
  Findings f("obstacle.world");
  std::vector<std::shared_ptr<const StaticShape>> shapes;
  std::vector<Opening> openings;
  guarded(f, "static_shapes() and openings()", [&] {
    shapes = src.static_shapes();
    openings = src.openings();
  });
  if (shapes.empty() && f.ok()) {
    f.skipped = "no static shapes with these parameters";
    return f;
  }
  for (const auto& s : shapes)
    if (!s) {
      f.expect(false, [] { return std::string("a static shape is null"); });
      return f;
    }
  guarded(f, "the static world", [&] {
    const StaticWorld world(shapes, openings, scene.arena_min, scene.arena_max);
    std::vector<LocalBox> boxes(shapes.size());
    for (size_t k = 0; k < shapes.size(); ++k) {
      std::string why;
      const bool ok = local_box(shapes[k]->collision_shape(), boxes[k], why);
      f.expect(ok, [&] { return "shape " + std::to_string(k) + ": " + why; });
      if (!ok) return;
    }
    RandomInputs rnd(o.seed + 7);
    std::vector<BetaPoint> got;
    for (int q = 0; q < 4 * o.trials; ++q) {
      const size_t k = static_cast<size_t>(rnd.integer(0, static_cast<int>(shapes.size()) - 1));
      const Vec3 p = around(rnd, boxes[k], 0.6);
      const double range = q % 10 == 0 ? 0.0 : rnd.uniform(0.0, 1.0);
      got.clear();
      world.static_points(p, range, got);
      std::vector<BetaPoint> want;
      double least = kInf;
      for (size_t j = 0; j < shapes.size(); ++j) {
        const Vec3 c = shapes[j]->closest_point(p);
        if ((p - c).norm() <= range) want.push_back(static_point(c, static_cast<int32_t>(j)));
        least = std::min(least, signed_distance(*shapes[j], p));
      }
      bool same = got.size() == want.size();
      for (size_t i = 0; same && i < got.size(); ++i)
        same = got[i].source == want[i].source && same_bits(got[i].p, want[i].p);
      f.expect(same, [&] {
        std::string g, w;
        for (const auto& b : got) g.append(" ").append(std::to_string(b.source));
        for (const auto& b : want) w.append(" ").append(std::to_string(b.source));
        return "static_points(" + vec(p) + ", range " + num(range) + ") found shapes {" + g +
               " } but the shapes within range are {" + w +
               " } (a collision_shape() that does not enclose its shape hides it from the broadphase)";
      });
      const double cl = world.clearance(p);
      f.expect(std::bit_cast<uint64_t>(cl) == std::bit_cast<uint64_t>(least), [&] {
        return "clearance(" + vec(p) + ") = " + num(cl) + ", but the least signed distance is " + num(least);
      });
    }
  });
  return f;
}

Findings obstacle_dynamic(const ObstacleSource& src, const ContractOptions& o) {
  Findings f("obstacle.dynamic");
  int n = 0;
  guarded(f, "dynamic_count()", [&] { n = src.dynamic_count(); });
  f.expect(n >= 0, [&] { return "dynamic_count() is " + std::to_string(n); });
  if (n <= 0) {
    if (f.ok()) f.skipped = "no dynamic obstacles with these parameters";
    return f;
  }
  std::vector<BetaPoint> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
  for (int trial = 0; trial < o.trials; ++trial) {
    const double t = 0.37 * trial;
    guarded(f, "dynamic_states(" + num(t) + ")", [&] {
      src.dynamic_states(t, a);
      src.dynamic_states(t, b);
      for (int k = 0; k < n; ++k) {
        const BetaPoint& x = a[static_cast<size_t>(k)];
        const BetaPoint& y = b[static_cast<size_t>(k)];
        f.expect(x.p.allFinite() && x.v.allFinite() && std::isfinite(x.radius) && x.radius > 0.0 && x.dynamic, [&] {
          return "dynamic obstacle " + std::to_string(k) + " at t = " + num(t) + ": p " + vec(x.p) + ", v " +
                 vec(x.v) + ", radius " + num(x.radius) + (x.dynamic ? "" : ", not marked dynamic");
        });
        f.expect(same_bits(x.p, y.p) && same_bits(x.v, y.v) && x.radius == y.radius, [&] {
          return "dynamic obstacle " + std::to_string(k) + " at t = " + num(t) + " differs when asked twice";
        });
      }
    });
  }
  return f;
}

}  // namespace gibbsflock::testing
