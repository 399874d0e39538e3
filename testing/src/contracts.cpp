// The contract kit's core (contracts.hpp): findings, the scene plugins are
// configured with and the random inputs. The checks of each kind are in
// contracts_energy.cpp, contracts_sampler.cpp, contracts_obstacle.cpp,
// contracts_controller.cpp and contracts_params.cpp; every check catches what
// the plugin throws and reports it as a finding, so a broken plugin never aborts the kit.
#include "gibbsflock/testing/contracts.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "contract_support.hpp"

namespace gibbsflock::testing {

namespace {
constexpr size_t kMaxMessages = 8;
}  // namespace

namespace internal {
std::string num(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}
std::string vec(const Vec3& v) {
  std::ostringstream os;
  os.precision(17);
  os << '[' << v.x() << ", " << v.y() << ", " << v.z() << ']';
  return os.str();
}
}  // namespace internal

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

}  // namespace gibbsflock::testing
