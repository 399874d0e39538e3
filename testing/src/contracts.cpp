// The contract checks (contracts.hpp). Every check catches what the plugin
// throws and reports it as a finding, so a broken plugin never aborts the kit.
#include "gibbsflock/testing/contracts.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>

#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/static_world.hpp"
#include "gibbsflock/testing/alloc_counter.hpp"

namespace gibbsflock::testing {

namespace {

constexpr size_t kMaxMessages = 8;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}
std::string vec(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

bool same_bits(const double* a, const double* b, size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) { return same_bits(a.data(), b.data(), 3); }

// |a - b| small against the magnitudes involved (a few roundings of one addition).
bool close_sum(double got, double base, double added) {
  return std::abs(got - (base + added)) <= 1e-12 * (1.0 + std::abs(base) + std::abs(added));
}

// Runs fn; a throw becomes a failed check naming what was being done.
template <class Fn>
void guarded(Findings& f, const std::string& doing, Fn&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    const std::string what = e.what();
    f.expect(false, [&] { return doing + " threw: " + what; });
  } catch (...) {
    f.expect(false, [&] { return doing + " threw a non-standard exception"; });
  }
}

// ---- energy inputs ----

// One random draw of what an energy sees for one clique member.
struct EnergyDraw {
  Limits limits;
  Agent member;
  std::vector<BetaPoint> now;    // obstacles at t (member.obstacles points here)
  std::vector<BetaPoint> moved;  // the same, dynamic ones moved to t + H
  std::vector<RobotState> neighbours;
  ReferenceSample ref_now, ref_h;
  double horizon = 0.15;
  Vec3 u_g = Vec3::Zero(), u_avoid = Vec3::Zero();
  Eigen::Matrix3Xd p, v;    // the member's candidate states at t + H
  Eigen::Matrix3Xd pb, vb;  // a neighbour's
  int trial = 0;

  HeuristicInput heuristic() const { return HeuristicInput{member, neighbours, ref_now, limits}; }
  UnaryInput unary() const { return UnaryInput{member, moved, ref_h, horizon, u_g, u_avoid, limits}; }
  std::string describe() const {
    std::ostringstream os;
    os << "trial " << trial << ": member p " << vec(member.state.p) << " v " << vec(member.state.v) << ", "
       << now.size() << " obstacle(s), " << neighbours.size() << " neighbour(s), reference p " << vec(ref_now.p)
       << ", " << p.cols() << " x " << pb.cols() << " candidates";
    return os.str();
  }
};

constexpr std::array<int, 6> kBlockSizes = {1, 2, 17, 64, 65, 130};
constexpr std::array<int, 3> kOtherSizes = {1, 5, 70};

void draw_energy(RandomInputs& rnd, const Limits& L, int trial, EnergyDraw& d) {
  d.limits = L;
  d.trial = trial;
  const bool degenerate = trial % 8 == 0;  // coincident points, a robot on its reference
  const Vec3 p0 = Vec3(4.0, 0.0, 1.5) + rnd.in_ball(1.0);
  const Vec3 v0 = rnd.in_ball(L.v_max);
  d.ref_now.p = degenerate ? p0 : Vec3(p0 + rnd.in_ball(2.0));
  d.ref_now.v = degenerate ? v0 : rnd.in_ball(L.v_max);
  d.ref_h.p = d.ref_now.p + d.horizon * d.ref_now.v;
  d.ref_h.v = d.ref_now.v;
  d.now.clear();
  const int n_obst = rnd.integer(0, 4);
  for (int k = 0; k < n_obst; ++k) {
    if (rnd.chance(0.6)) {
      d.now.push_back(static_point(degenerate && k == 0 ? p0 : Vec3(p0 + rnd.at_distance(0.02, 0.6)), k));
    } else {
      d.now.push_back(sphere(p0 + rnd.at_distance(0.1, 0.8), rnd.uniform(0.05, 0.2), rnd.in_ball(L.v_max), k));
    }
  }
  d.moved = d.now;
  for (BetaPoint& b : d.moved)
    if (b.dynamic) b.p += d.horizon * b.v;
  d.neighbours.clear();
  const int n_nb = rnd.integer(0, 4);
  for (int k = 0; k < n_nb; ++k)
    d.neighbours.push_back(
        RobotState{degenerate && k == 0 ? p0 : Vec3(p0 + rnd.at_distance(0.05, 0.9)), rnd.in_ball(L.v_max)});
  d.member = agent(0, p0, v0, std::span<const BetaPoint>(d.now.data(), d.now.size()), rnd.in_ball(L.u_max));
  d.u_g = rnd.in_ball(2.0 * L.u_max);
  d.u_avoid = rnd.chance(0.3) ? Vec3::Zero() : rnd.in_ball(L.u_max);
  const int m = kBlockSizes[static_cast<size_t>(trial) % kBlockSizes.size()];
  d.p.resize(3, m);
  d.v.resize(3, m);
  for (int c = 0; c < m; ++c) {
    d.p.col(c) = p0 + d.horizon * v0 + rnd.in_ball(0.3);
    d.v.col(c) = rnd.in_ball(L.v_max);
  }
  if (degenerate) {  // candidates exactly on an obstacle, on the reference, at rest
    d.p.col(0) = d.now.empty() ? d.ref_h.p : d.moved[0].p;
    d.v.col(0) = Vec3::Zero();
    if (m > 1) {
      d.p.col(1) = d.ref_h.p;
      d.v.col(1) = d.ref_h.v;
    }
  }
  const int n = kOtherSizes[static_cast<size_t>(trial) % kOtherSizes.size()];
  const Vec3 q0 = d.neighbours.empty() ? Vec3(p0 + rnd.at_distance(0.05, 0.9)) : d.neighbours[0].p;
  d.pb.resize(3, n);
  d.vb.resize(3, n);
  for (int c = 0; c < n; ++c) {
    d.pb.col(c) = q0 + rnd.in_ball(0.3);
    d.vb.col(c) = rnd.in_ball(L.v_max);
  }
  if (degenerate) d.pb.col(0) = d.p.col(0);
}

// ---- controller inputs ----

// Cliques of every size 1..max_clique in turn, drawn up front (so that drawing
// allocates before any allocation is counted). Held by pointer: observations
// point into them.
std::vector<std::unique_ptr<Clique>> draw_cliques(uint64_t seed, int count, const ContractOptions& o) {
  RandomInputs rnd(seed);
  std::vector<std::unique_ptr<Clique>> out;
  for (int k = 0; k < count; ++k) {
    auto c = std::make_unique<Clique>();
    rnd.clique(*c, 1 + k % std::max(1, o.max_clique), o.max_obstacles, o.limits);
    c->step = k;
    out.push_back(std::move(c));
  }
  return out;
}

// ---- obstacle shapes ----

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

// ---- params ----

bool same_value(const Value& a, const Value& b, const std::string& name, std::string* why);

bool same_entry(const PluginEntry& a, const PluginEntry& b, const std::string& where, std::string* why) {
  if (a.kind != b.kind || a.type != b.type || a.name != b.name || a.library != b.library) {
    if (why)
      *why = where + ": entry {type: " + a.type + ", name: " + a.name + "} came back as {type: " + b.type +
             ", name: " + b.name + "}";
    return false;
  }
  std::string inner;
  if (!same_params(a.params, b.params, &inner)) {
    if (why) *why = where + "." + inner;
    return false;
  }
  return true;
}

bool same_value(const Value& a, const Value& b, const std::string& name, std::string* why) {
  auto differ = [&](const std::string& what) {
    if (why) *why = name + ": " + what;
    return false;
  };
  if (a.type != b.type) return differ(std::string("type ") + to_string(a.type) + " came back as " + to_string(b.type));
  switch (a.type) {
    case ParamType::Bool:
      if (a.b != b.b) return differ(std::string(a.b ? "true" : "false") + " came back as " + (b.b ? "true" : "false"));
      break;
    case ParamType::Int:
      if (a.i != b.i) return differ(std::to_string(a.i) + " came back as " + std::to_string(b.i));
      break;
    case ParamType::Double:
      if (std::bit_cast<uint64_t>(a.d) != std::bit_cast<uint64_t>(b.d))
        return differ(num(a.d) + " came back as " + num(b.d));
      break;
    case ParamType::String:
    case ParamType::Choice:
      if (a.s != b.s) return differ("\"" + a.s + "\" came back as \"" + b.s + "\"");
      break;
    case ParamType::Vector:
      if (a.vec.size() != b.vec.size() || !same_bits(a.vec.data(), b.vec.data(), a.vec.size()))
        return differ("a vector of " + std::to_string(a.vec.size()) + " came back different");
      break;
    case ParamType::Strings:
      if (a.strings != b.strings) return differ("a list of strings came back different");
      break;
    case ParamType::Points:
      if (a.points.size() != b.points.size()) return differ("a point list changed its length");
      for (size_t k = 0; k < a.points.size(); ++k)
        if (a.points[k].size() != b.points[k].size() ||
            !same_bits(a.points[k].data(), b.points[k].data(), a.points[k].size()))
          return differ("point " + std::to_string(k) + " came back different");
      break;
    case ParamType::Section:
    case ParamType::Records:
      if (a.records.size() != b.records.size()) return differ("a list of records changed its length");
      for (size_t k = 0; k < a.records.size(); ++k) {
        std::string inner;
        if (!same_params(a.records[k], b.records[k], &inner))
          return differ((a.type == ParamType::Records ? "[" + std::to_string(k) + "]." : std::string()) + inner);
      }
      break;
    case ParamType::Plugin:
    case ParamType::PluginList:
      if (a.plugins.size() != b.plugins.size()) return differ("a list of plugin entries changed its length");
      for (size_t k = 0; k < a.plugins.size(); ++k)
        if (!same_entry(a.plugins[k], b.plugins[k], name + "[" + std::to_string(k) + "]", why)) return false;
      break;
  }
  return true;
}

// Within the declared bounds (open or closed)?
bool in_bounds(double x, const ParamSpec& s) {
  if (!std::isfinite(x)) return false;
  if (s.lower_open ? !(x > s.lower) : !(x >= s.lower)) return false;
  if (s.upper_open ? !(x < s.upper) : !(x <= s.upper)) return false;
  return true;
}

// Moves every number of `params` (declared by `specs`) to a neighbouring
// value within bounds: doubles to the next representable one, integers by 1.
bool nudge(Params& params, const std::vector<ParamSpec>& specs) {
  bool any = false;
  for (auto& [name, value] : params.items) {
    const auto spec = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == name; });
    if (spec == specs.end()) continue;
    if (value.type == ParamType::Double) {
      for (const double to : {kInf, -kInf}) {
        const double x = std::nextafter(value.d, to);
        if (std::isnormal(x) && in_bounds(x, *spec)) {
          value.d = x;
          any = true;
          break;
        }
      }
    } else if (value.type == ParamType::Int) {
      for (const int64_t step : {int64_t{1}, int64_t{-1}}) {
        const int64_t x = value.i + step;
        if (in_bounds(static_cast<double>(x), *spec)) {
          value.i = x;
          any = true;
          break;
        }
      }
    } else if (value.type == ParamType::Section || value.type == ParamType::Records) {
      for (Params& r : value.records) any = nudge(r, spec->fields) || any;
    }
  }
  return any;
}

}  // namespace

// ---- Findings ----

void Findings::expect(bool ok, const std::function<std::string()>& what) {
  ++checked;
  if (ok) return;
  ++failed;
  if (messages.size() < kMaxMessages) messages.push_back(what());
}

std::string Findings::report() const {
  std::ostringstream os;
  os << contract << ": ";
  if (!skipped.empty()) {
    os << "skipped (" << skipped << ")";
    return os.str();
  }
  if (ok()) {
    os << checked << " checks passed";
    return os.str();
  }
  os << failed << " of " << checked << " checks failed";
  for (const auto& m : messages) os << "\n  " << m;
  if (failed > static_cast<int64_t>(messages.size()))
    os << "\n  ... and " << failed - static_cast<int64_t>(messages.size()) << " more";
  return os.str();
}

// ---- scene and random inputs ----

SceneInfo contract_scene(const ContractOptions& o) {
  SceneInfo s = default_scene();
  s.scene_name = "contract";
  s.seed = o.seed;
  s.limits = o.limits;
  s.plant = Plant(o.limits.u_max, o.limits.v_max);
  s.group = "kit";
  s.group_index = 0;
  s.group_count = o.max_clique;
  s.robot_count = o.max_clique;
  s.max_obstacle_points = o.max_obstacles;
  s.threads = 1;
  s.start = Vec3(2.0, 0.0, 1.5);
  s.goal = Vec3(14.0, 0.0, 1.5);
  return s;
}

double RandomInputs::uniform(double lo, double hi) {
  if (!(hi > lo)) return lo;
  return std::uniform_real_distribution<double>(lo, hi)(rng_);
}
int RandomInputs::integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, std::max(lo, hi))(rng_); }
bool RandomInputs::chance(double p) { return uniform(0.0, 1.0) < p; }
Vec3 RandomInputs::unit() {
  std::normal_distribution<double> n(0.0, 1.0);
  while (true) {
    const Vec3 d(n(rng_), n(rng_), n(rng_));
    const double r = d.norm();
    if (r > 1e-6) return d / r;
  }
}
Vec3 RandomInputs::in_ball(double radius) { return unit() * (radius * std::cbrt(uniform(0.0, 1.0))); }
Vec3 RandomInputs::at_distance(double lo, double hi) { return unit() * uniform(lo, std::max(lo, hi)); }

void RandomInputs::clique(Clique& c, int members, int max_obstacles, const Limits& L) {
  c.agents.clear();
  c.obstacles.clear();
  const Vec3 center(uniform(3.0, 13.0), uniform(-2.0, 2.0), uniform(0.8, 2.2));
  for (int k = 0; k < members; ++k) {
    const Vec3 p = k == 0 ? center : Vec3(center + at_distance(2.0 * L.radius + 0.01, L.sensing_radius));
    std::vector<BetaPoint> obst;
    const int n = integer(0, max_obstacles);
    for (int j = 0; j < n; ++j) {
      if (chance(0.6)) {
        obst.push_back(static_point(p + at_distance(L.radius + 0.02, L.sensing_radius), j));
      } else {
        const double r = uniform(0.05, 0.2);
        obst.push_back(sphere(p + at_distance(L.radius + r + 0.02, L.sensing_radius + r), r, in_ball(L.v_max), j));
      }
    }
    c.add(p, in_ball(L.v_max), in_ball(L.u_max), std::move(obst));
  }
  c.reference = LineReference(center + in_ball(1.5), in_ball(L.v_max));
  c.t = uniform(0.0, 20.0);
  c.limits = L;
}

// ---- energies ----

Findings energy_finite(const Energy& e, const ContractOptions& o) {
  Findings f("energy.finite");
  RandomInputs rnd(o.seed);
  EnergyDraw d;
  for (int trial = 0; trial < o.trials; ++trial) {
    draw_energy(rnd, o.limits, trial, d);
    guarded(f, "add_heuristic (" + d.describe() + ")", [&] {
      HeuristicSum sum;
      e.add_heuristic(d.heuristic(), sum);
      f.expect(sum.total.allFinite() && sum.avoidance.allFinite(), [&] {
        return "add_heuristic gave total " + vec(sum.total) + ", avoidance " + vec(sum.avoidance) + " (" +
               d.describe() + ")";
      });
    });
    guarded(f, "add_unary (" + d.describe() + ")", [&] {
      Eigen::VectorXd out = Eigen::VectorXd::Zero(d.p.cols());
      e.add_unary(d.unary(), d.p, d.v, out);
      Eigen::Index bad = -1;
      for (Eigen::Index m = 0; m < out.size() && bad < 0; ++m)
        if (!std::isfinite(out(m))) bad = m;
      f.expect(bad < 0, [&] {
        return "add_unary gave " + num(out(bad)) + " for candidate " + std::to_string(bad) + " (p " +
               vec(d.p.col(bad)) + ", v " + vec(d.v.col(bad)) + "; " + d.describe() + ")";
      });
    });
    if (!e.is_pairwise()) continue;
    guarded(f, "add_pairwise (" + d.describe() + ")", [&] {
      Eigen::MatrixXd out = Eigen::MatrixXd::Zero(d.p.cols(), d.pb.cols());
      e.add_pairwise(d.p, d.v, d.pb, d.vb, out);
      f.expect(out.allFinite(), [&] { return "add_pairwise gave a non-finite entry (" + d.describe() + ")"; });
    });
  }
  return f;
}

Findings energy_additive(const Energy& e, const ContractOptions& o) {
  Findings f("energy.additive");
  RandomInputs rnd(o.seed + 1);
  EnergyDraw d;
  constexpr double kGuard = 1234.5;
  for (int trial = 0; trial < o.trials; ++trial) {
    draw_energy(rnd, o.limits, trial, d);
    guarded(f, "add_heuristic (" + d.describe() + ")", [&] {
      HeuristicSum zero, sum;
      sum.total = rnd.in_ball(5.0);
      sum.avoidance = rnd.in_ball(5.0);
      const HeuristicSum base = sum;
      e.add_heuristic(d.heuristic(), zero);
      e.add_heuristic(d.heuristic(), sum);
      bool ok = true;
      for (int a = 0; a < 3; ++a)
        ok = ok && close_sum(sum.total[a], base.total[a], zero.total[a]) &&
             close_sum(sum.avoidance[a], base.avoidance[a], zero.avoidance[a]);
      f.expect(ok, [&] {
        return "add_heuristic does not add to the sum: from total " + vec(base.total) + " it gave " +
               vec(sum.total) + " (from zero: " + vec(zero.total) + "), avoidance " + vec(base.avoidance) +
               " -> " + vec(sum.avoidance) + " (from zero: " + vec(zero.avoidance) + "); " + d.describe();
      });
    });
    guarded(f, "add_unary (" + d.describe() + ")", [&] {
      const Eigen::Index m = d.p.cols();
      Eigen::VectorXd zero = Eigen::VectorXd::Zero(m);
      Eigen::VectorXd big = Eigen::VectorXd::Constant(m + 4, kGuard);
      for (Eigen::Index k = 0; k < m; ++k) big(2 + k) = rnd.uniform(-10.0, 10.0);
      const Eigen::VectorXd base = big;
      e.add_unary(d.unary(), d.p, d.v, zero);
      e.add_unary(d.unary(), d.p, d.v, big.segment(2, m));
      f.expect(big(0) == kGuard && big(1) == kGuard && big(m + 2) == kGuard && big(m + 3) == kGuard,
               [&] { return "add_unary wrote outside its block of the buffer (" + d.describe() + ")"; });
      Eigen::Index bad = -1;
      for (Eigen::Index k = 0; k < m && bad < 0; ++k)
        if (!close_sum(big(2 + k), base(2 + k), zero(k))) bad = k;
      f.expect(bad < 0, [&] {
        return "add_unary does not add: entry " + std::to_string(bad) + " was " + num(base(2 + bad)) +
               ", became " + num(big(2 + bad)) + ", and from zero it is " + num(zero(bad)) + " (" + d.describe() + ")";
      });
    });
    if (!e.is_pairwise()) continue;
    guarded(f, "add_pairwise (" + d.describe() + ")", [&] {
      const Eigen::Index m = d.p.cols(), n = d.pb.cols();
      Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(m, n);
      Eigen::MatrixXd big = Eigen::MatrixXd::Constant(m + 3, n + 2, kGuard);
      for (Eigen::Index c = 0; c < n; ++c)
        for (Eigen::Index r = 0; r < m; ++r) big(1 + r, 1 + c) = rnd.uniform(-10.0, 10.0);
      const Eigen::MatrixXd base = big;
      e.add_pairwise(d.p, d.v, d.pb, d.vb, zero);
      e.add_pairwise(d.p, d.v, d.pb, d.vb, big.block(1, 1, m, n));
      bool guards = true, adds = true;
      for (Eigen::Index c = 0; c < n + 2; ++c)
        for (Eigen::Index r = 0; r < m + 3; ++r) {
          const bool in_block = r >= 1 && r <= m && c >= 1 && c <= n;
          if (!in_block) guards = guards && big(r, c) == kGuard;
          else adds = adds && close_sum(big(r, c), base(r, c), zero(r - 1, c - 1));
        }
      f.expect(guards, [&] { return "add_pairwise wrote outside its block of the matrix (" + d.describe() + ")"; });
      f.expect(adds, [&] { return "add_pairwise does not add into the matrix (" + d.describe() + ")"; });
    });
  }
  return f;
}

Findings energy_gradient(const Energy& e, const ContractOptions& o) {
  Findings f("energy.gradient");
  if (!e.heuristic_is_gradient()) {
    f.skipped = "the energy does not declare heuristic_is_gradient()";
    return f;
  }
  const Limits& L = o.limits;
  RandomInputs rnd(o.seed + 2);
  constexpr double h = 1e-6;
  for (int trial = 0; trial < o.trials; ++trial) {
    const Vec3 V = rnd.in_ball(L.v_max);  // every velocity: damping terms vanish
    const Vec3 p0 = Vec3(4.0, 0.0, 1.5) + rnd.in_ball(1.0);
    std::vector<BetaPoint> obst;
    const int n_obst = rnd.integer(0, 4);
    for (int k = 0; k < n_obst; ++k) {
      BetaPoint b = rnd.chance(0.6) ? static_point(p0 + rnd.at_distance(0.03, 0.6), k)
                                    : sphere(p0 + rnd.at_distance(0.15, 0.8), rnd.uniform(0.05, 0.2), V, k);
      b.v = V;
      obst.push_back(b);
    }
    std::vector<RobotState> nbs;
    const int n_nb = rnd.integer(0, 4);
    for (int k = 0; k < n_nb; ++k) nbs.push_back(RobotState{p0 + rnd.at_distance(0.05, 0.9), V});
    const ReferenceSample ref{p0 + rnd.in_ball(2.0), V};
    const Agent self = agent(0, p0, V, obst);
    std::ostringstream where;
    where << "trial " << trial << ": p " << vec(p0) << ", v " << vec(V) << ", " << obst.size() << " obstacle(s), "
          << nbs.size() << " neighbour(s), reference p " << vec(ref.p);
    guarded(f, "the gradient check (" + where.str() + ")", [&] {
      HeuristicSum sum;
      e.add_heuristic(HeuristicInput{self, nbs, ref, L}, sum);
      Eigen::Matrix3Xd P(3, 6), Vm(3, 6);
      for (int a = 0; a < 3; ++a) {
        P.col(2 * a) = p0 + h * Vec3::Unit(a);
        P.col(2 * a + 1) = p0 - h * Vec3::Unit(a);
      }
      for (int c = 0; c < 6; ++c) Vm.col(c) = V;
      Eigen::VectorXd U = Eigen::VectorXd::Zero(6);
      e.add_unary(UnaryInput{self, obst, ref, 0.15, Vec3::Zero(), Vec3::Zero(), L}, P, Vm, U);
      if (e.is_pairwise()) {
        for (const RobotState& nb : nbs) {
          Eigen::Matrix3Xd pb = nb.p, vb = nb.v;
          Eigen::MatrixXd out = Eigen::MatrixXd::Zero(6, 1);
          e.add_pairwise(P, Vm, pb, vb, out);
          U += out.col(0);
        }
      }
      Vec3 grad;
      for (int a = 0; a < 3; ++a) grad[a] = (U(2 * a) - U(2 * a + 1)) / (2.0 * h);
      const double err = (sum.total + grad).norm();
      const double tol = 1e-5 * (1.0 + grad.norm()) + 1e-8 * (1.0 + U.cwiseAbs().maxCoeff());
      f.expect(std::isfinite(err) && err <= tol, [&] {
        return "add_heuristic total " + vec(sum.total) + " is not minus the finite-difference gradient " +
               vec(grad) + " (|difference| " + num(err) + " > " + num(tol) + "; " + where.str() + ")";
      });
    });
  }
  return f;
}

// ---- samplers ----

namespace {
Vec3 draw_u_g(RandomInputs& rnd, int trial, double u_max) {
  switch (trial % 6) {
    case 0: return Vec3::Zero();
    case 1: return u_max * rnd.unit();
    case 2: return 1e-13 * rnd.unit();
    case 3: return 50.0 * u_max * rnd.unit();
    default: return rnd.in_ball(3.0 * u_max);
  }
}
double draw_u_max(int trial, const Limits& L) {
  const double choices[] = {L.u_max, 0.05, 2.0};
  return choices[trial % 3];
}
constexpr double kSentinel = 1.2345678901234567e300;
}  // namespace

Findings sampler_capacity(const Sampler& s, const ContractOptions& o) {
  Findings f("sampler.capacity");
  int cap = 0;
  guarded(f, "capacity()", [&] { cap = s.capacity(); });
  f.expect(cap >= 1, [&] { return "capacity() is " + std::to_string(cap) + ": a sampler offers at least one candidate"; });
  if (cap < 1) return f;
  constexpr int kGuardCols = 2;
  RandomInputs rnd(o.seed + 3);
  for (int trial = 0; trial < o.trials; ++trial) {
    const double u_max = draw_u_max(trial, o.limits);
    const Vec3 u_g = draw_u_g(rnd, trial, u_max);
    Eigen::Matrix3Xd buf = Eigen::Matrix3Xd::Constant(3, cap + kGuardCols, kSentinel);
    guarded(f, "sample(u_g " + vec(u_g) + ", u_max " + num(u_max) + ")", [&] {
      const int n = s.sample(u_g, u_max, buf.leftCols(cap));
      f.expect(n >= 1 && n <= cap, [&] {
        return "sample(u_g " + vec(u_g) + ", u_max " + num(u_max) + ") returned " + std::to_string(n) +
               " candidates; capacity() is " + std::to_string(cap);
      });
      bool guards = true;
      for (int c = cap; c < cap + kGuardCols; ++c)
        for (int a = 0; a < 3; ++a) guards = guards && std::bit_cast<uint64_t>(buf(a, c)) == std::bit_cast<uint64_t>(kSentinel);
      f.expect(guards, [&] {
        return "sample(u_g " + vec(u_g) + ", u_max " + num(u_max) + ") wrote past capacity() = " +
               std::to_string(cap) + " columns";
      });
    });
  }
  return f;
}

Findings sampler_deterministic(const Sampler& a, const Sampler& b, const ContractOptions& o) {
  Findings f("sampler.deterministic");
  int cap = 0;
  guarded(f, "capacity()", [&] { cap = std::max(a.capacity(), b.capacity()); });
  if (cap < 1) return f;
  RandomInputs rnd(o.seed + 4);
  for (int trial = 0; trial < o.trials; ++trial) {
    const double u_max = draw_u_max(trial, o.limits);
    const Vec3 u_g = draw_u_g(rnd, trial, u_max);
    const std::string call = "sample(u_g " + vec(u_g) + ", u_max " + num(u_max) + ")";
    guarded(f, call, [&] {
      // Two spare columns each: a sampler that writes past its block must not corrupt the heap here.
      Eigen::Matrix3Xd x1 = Eigen::Matrix3Xd::Zero(3, cap + 2), x2 = x1, x3 = x1;
      const int n1 = std::clamp(a.sample(u_g, u_max, x1.leftCols(cap)), 0, cap);
      const int n2 = std::clamp(a.sample(u_g, u_max, x2.leftCols(cap)), 0, cap);
      const int n3 = std::clamp(b.sample(u_g, u_max, x3.leftCols(cap)), 0, cap);
      auto first_difference = [&](const Eigen::Matrix3Xd& y, int n) {
        for (int c = 0; c < n; ++c)
          if (!same_bits(x1.col(c).data(), y.col(c).data(), 3)) return c;
        return -1;
      };
      const int d2 = n1 == n2 ? first_difference(x2, n1) : 0;
      f.expect(n1 == n2 && d2 < 0, [&] {
        return call + " called twice on one object gave " + std::to_string(n1) + " then " + std::to_string(n2) +
               " candidates, first difference in column " + std::to_string(d2) + ": " + vec(x1.col(d2)) + " vs " +
               vec(x2.col(d2));
      });
      const int d3 = n1 == n3 ? first_difference(x3, n1) : 0;
      f.expect(n1 == n3 && d3 < 0, [&] {
        return call + " on two objects built from the same entry gave " + std::to_string(n1) + " and " +
               std::to_string(n3) + " candidates, first difference in column " + std::to_string(d3) + ": " +
               vec(x1.col(d3)) + " vs " + vec(x3.col(d3));
      });
    });
  }
  return f;
}

Findings sampler_within_u_max(const Sampler& s, const ContractOptions& o) {
  Findings f("sampler.within_u_max");
  int cap = 0;
  guarded(f, "capacity()", [&] { cap = s.capacity(); });
  if (cap < 1) return f;
  RandomInputs rnd(o.seed + 5);
  for (int trial = 0; trial < o.trials; ++trial) {
    const double u_max = draw_u_max(trial, o.limits);
    const Vec3 u_g = draw_u_g(rnd, trial, u_max);
    const std::string call = "sample(u_g " + vec(u_g) + ", u_max " + num(u_max) + ")";
    guarded(f, call, [&] {
      Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, cap + 2);  // spare columns, as above
      const int n = std::clamp(s.sample(u_g, u_max, x.leftCols(cap)), 0, cap);
      for (int c = 0; c < n; ++c) {
        const Vec3 u = x.col(c);
        f.expect(u.allFinite() && u.norm() <= u_max * (1.0 + 1e-12), [&] {
          return call + ": candidate " + std::to_string(c) + " = " + vec(u) + " has |u| = " + num(u.norm()) +
                 " > u_max";
        });
      }
    });
  }
  return f;
}

// ---- obstacle sources ----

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

// ---- controllers ----

Findings controller_finite(Controller& c, const ContractOptions& o) {
  Findings f("controller.finite");
  auto cliques = draw_cliques(o.seed + 8, o.trials, o);
  for (auto& cl : cliques) {
    const Observation obs = cl->observation();
    const std::string at = "a clique of " + std::to_string(obs.clique.size()) + " at t = " + num(obs.t) + ", step " +
                           std::to_string(obs.step) + ", robot at " + vec(obs.clique[0].state.p);
    guarded(f, "compute(" + at + ")", [&] {
      ControlReport report;
      const Vec3 u = c.compute(obs, report);
      f.expect(u.allFinite(), [&] { return "compute(" + at + ") returned " + vec(u); });
    });
  }
  return f;
}

Findings controller_deterministic(Controller& a, Controller& b, const ContractOptions& o) {
  Findings f("controller.deterministic");
  auto cliques = draw_cliques(o.seed + 9, o.trials, o);
  for (auto& cl : cliques) {
    const Observation obs = cl->observation();
    const std::string at = "a clique of " + std::to_string(obs.clique.size()) + " at step " + std::to_string(obs.step);
    guarded(f, "compute(" + at + ")", [&] {
      ControlReport ra, rb;
      const Vec3 ua = a.compute(obs, ra);
      const Vec3 ub = b.compute(obs, rb);
      f.expect(same_bits(ua, ub), [&] {
        return "compute(" + at + ") gave " + vec(ua) + " and " + vec(ub) +
               " on two objects built from the same entry, after the same observations";
      });
      f.expect(ra.candidates == rb.candidates && ra.iterations == rb.iterations &&
                   ra.energy_evaluations == rb.energy_evaluations && ra.reused_evaluations == rb.reused_evaluations,
               [&] { return "compute(" + at + ") filled different reports on two objects built from the same entry"; });
    });
  }
  return f;
}

Findings controller_no_allocation(Controller& c, const ContractOptions& o) {
  Findings f("controller.no_allocation");
  if (!allocation_counting()) {
    f.skipped = "allocations are not counted in this build (sanitizers)";
    return f;
  }
  auto warm = draw_cliques(o.seed + 10, o.trials, o);
  auto measured = draw_cliques(o.seed + 11, o.trials, o);
  std::vector<Observation> obs_warm, obs_measured;
  for (auto& cl : warm) obs_warm.push_back(cl->observation());
  for (auto& cl : measured) obs_measured.push_back(cl->observation());
  guarded(f, "the warm-up pass", [&] {
    for (const Observation& obs : obs_warm) {
      ControlReport r;
      c.compute(obs, r);
    }
  });
  if (!f.ok()) return f;
  std::vector<long> counts(obs_measured.size(), 0);
  guarded(f, "the measured pass", [&] {
    for (size_t k = 0; k < obs_measured.size(); ++k) {
      ControlReport r;
      const AllocationScope scope;
      c.compute(obs_measured[k], r);
      counts[k] = scope.count();
    }
  });
  for (size_t k = 0; k < counts.size(); ++k)
    f.expect(counts[k] == 0, [&] {
      return "compute() allocated " + std::to_string(counts[k]) + " time(s) for a clique of " +
             std::to_string(obs_measured[k].clique.size()) + " (step " + std::to_string(obs_measured[k].step) +
             ") after a warm-up over " + std::to_string(obs_warm.size()) + " cliques of up to " +
             std::to_string(o.max_clique) + " members";
    });
  return f;
}

// ---- params ----

bool same_params(const Params& a, const Params& b, std::string* why) {
  if (a.items.size() != b.items.size()) {
    if (why) *why = "(" + std::to_string(a.items.size()) + " keys came back as " + std::to_string(b.items.size()) + ")";
    return false;
  }
  for (size_t k = 0; k < a.items.size(); ++k) {
    if (a.items[k].first != b.items[k].first) {
      if (why) *why = a.items[k].first + " came back as " + b.items[k].first;
      return false;
    }
    if (!same_value(a.items[k].second, b.items[k].second, a.items[k].first, why)) return false;
  }
  return true;
}

Findings params_round_trip(const Registry& registry, const PluginEntry& entry) {
  Findings f("params.round_trip");
  auto emit = [&](const PluginEntry& e) {
    Params wrapper;
    Value v;
    v.type = ParamType::Plugin;
    v.plugins.push_back(e);
    wrapper.items.emplace_back("plugin", std::move(v));
    return emit_params_yaml(wrapper);
  };
  auto trip = [&](const PluginEntry& e1, const std::string& label) {
    const std::string y1 = emit(e1);
    try {
      const ConfigNode root = parse_yaml_string(y1, "<effective config.yaml>");
      const Params back =
          validate_section(root, {ParamSpec::plugin("plugin", e1.kind, "the entry under test")}, registry, "");
      const PluginEntry& e2 = back.get_plugin("plugin");
      std::string why;
      const bool same = same_entry(e1, e2, e1.type, &why);
      f.expect(same, [&] { return label + ": " + why + ", through\n" + y1; });
      const std::string y2 = emit(e2);
      f.expect(y1 == y2, [&] { return label + ": the effective configuration changed on a second trip:\n" + y1 + "then\n" + y2; });
    } catch (const std::exception& ex) {
      const std::string what = ex.what();
      f.expect(false, [&] { return label + ": the effective configuration does not validate again: " + what + "\n" + y1; });
    }
  };
  trip(entry, "as written");
  if (const PluginInfo* info = registry.find(entry.kind, entry.type)) {
    PluginEntry moved = entry;
    if (nudge(moved.params, info->parameters)) trip(moved, "every number moved to its next value");
  }
  return f;
}

}  // namespace gibbsflock::testing
