#include "gibbsflock/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "gibbsflock/perception.hpp"
#include "gibbsflock/static_world.hpp"

namespace gibbsflock {

PlantStep plant_step(const RobotState& x, const Vec3& u, double dt, double u_max, double v_max) {
  PlantStep s;
  s.u_saturated = u;
  const double un = u.norm();
  if (un > u_max) s.u_saturated *= u_max / un;
  Vec3 v_next = x.v + dt * s.u_saturated;
  const double vn = v_next.norm();
  if (vn > v_max) v_next *= v_max / vn;
  s.u_applied = (v_next - x.v) / dt;
  s.next.v = v_next;
  s.next.p = x.p + dt * x.v + 0.5 * dt * dt * s.u_applied;
  return s;
}

namespace {

// Deterministic uniform draws in [0, 1) that do not depend on the standard
// library's distribution implementation (splitmix64).
struct SplitMix {
  uint64_t s;
  explicit SplitMix(uint64_t seed) : s(seed) {}
  uint64_t next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

bool finite(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

std::string where(const GroupRuntime& g, int robot, int64_t step, double t) {
  std::ostringstream os;
  os << "group " << g.name << ", robot " << robot << " (#" << (robot - g.first) << " of the group), step " << step
     << " (t = " << t << " s)";
  return os.str();
}

}  // namespace

CommandTransport::~CommandTransport() = default;

Simulation::Simulation(const LoadedScene& scene, const Registry& registry, int threads)
    : Simulation(scene, registry, SimulationOptions{threads, nullptr, -1}) {}

Simulation::Simulation(const LoadedScene& scene, const Registry& registry, const SimulationOptions& options)
    : registry_(registry), transport_(options.transport), only_robot_(options.only_robot),
      threads_(std::max(1, options.threads)) {
  const Params& s = scene.params;
  scene_name_ = s.get_string("name");
  seed_ = static_cast<uint64_t>(s.get_int("seed"));
  const Params& time = s.get_section("time");
  dt_ = time.get_double("dt");
  total_steps_ = static_cast<int64_t>(std::llround(time.get_double("duration") / dt_));
  const Params& robot = s.get_section("robot");
  limits_ = Limits{robot.get_double("radius"), robot.get_double("v_max"), robot.get_double("u_max"),
                   robot.get_double("sensing_radius")};
  const Params& arena = s.get_section("arena");
  arena_min_ = arena.get_vec3("min");
  arena_max_ = arena.get_vec3("max");
  const Params& success = s.get_section("success");
  centroid_tol_ = success.get_double("centroid_tolerance");
  robot_tol_ = success.get_double("robot_tolerance");
  steady_tol_ = s.get_section("metrics").get_double("steady_velocity_tolerance");
  sensing_ = SensingOptions::from(s.get_section("sensing"), dt_);
  exact_sensing_ = sensing_.exact();
  noise_ = SensingNoise(seed_);
  control_budget_ = time.get_double("control_budget");
  fail_over_budget_ = time.get_string("over_budget") == "fail";

  SceneInfo info;
  info.scene_name = scene_name_;
  info.scene_dir = scene.dir;
  info.seed = seed_;
  info.dt = dt_;
  info.duration = time.get_double("duration");
  info.limits = limits_;
  info.arena_min = arena_min_;
  info.arena_max = arena_max_;

  // Obstacles first: the world is what planners and start checks need.
  HostBuildContext obstacle_ctx(registry, info);
  std::vector<std::shared_ptr<const StaticShape>> shapes;
  std::vector<Opening> openings;
  double max_dynamic_radius = limits_.radius;
  for (const PluginEntry& e : s.get_plugins("obstacles")) {
    sources_.push_back(obstacle_ctx.create<ObstacleSource>(e));
    auto& src = *sources_.back();
    for (auto& sh : src.static_shapes()) shapes.push_back(sh);
    for (auto& o : src.openings()) openings.push_back(o);
    dynamic_offset_.push_back(static_cast<int>(dynamic_.size()));
    dynamic_.resize(dynamic_.size() + static_cast<size_t>(src.dynamic_count()));
  }
  world_ = std::make_unique<StaticWorld>(std::move(shapes), std::move(openings), arena_min_, arena_max_);
  info.world = world_.get();
  for (size_t k = 0; k < sources_.size(); ++k) {
    auto& src = *sources_[k];
    const int n = src.dynamic_count();
    if (n > 0) {
      src.dynamic_states(0.0, std::span<BetaPoint>(dynamic_.data() + dynamic_offset_[k], static_cast<size_t>(n)));
      for (int j = 0; j < n; ++j) max_dynamic_radius = std::max(max_dynamic_radius, dynamic_[dynamic_offset_[k] + j].radius);
    }
  }

  // Groups: start lattice, reference, one controller per robot.
  std::vector<std::unique_ptr<HostBuildContext>> contexts;  // one per group, kept for the controllers
  std::vector<const PluginEntry*> controller_entries;
  int gi = 0;
  for (const Params& g : s.get_records("groups")) {
    GroupRuntime rt;
    rt.name = g.get_string("name");
    rt.first = static_cast<int>(states_.size());
    rt.count = static_cast<int>(g.get_int("count"));
    rt.start = g.get_vec3("start");
    rt.goal = g.get_vec3("goal");
    SceneInfo ginfo = info;
    ginfo.group = rt.name;
    ginfo.group_index = gi;
    ginfo.group_count = rt.count;
    ginfo.start = rt.start;
    ginfo.goal = rt.goal;
    contexts.push_back(std::make_unique<HostBuildContext>(registry, ginfo));
    HostBuildContext& ctx = *contexts.back();
    // A robot's node builds only its own group's reference and its own controller.
    const int node_robot = options.only_robot;
    const bool own_group = node_robot < 0 || (node_robot >= rt.first && node_robot < rt.first + rt.count);
    const auto r0 = std::chrono::steady_clock::now();
    if (own_group) rt.reference = ctx.create<Reference>(g.get_plugin("reference"));
    rt.reference_build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    const PluginEntry& ce = g.get_plugin("controller");
    controller_entries.push_back(&ce);
    rt.controller_type = ce.type;
    // A square lattice in the horizontal plane, centred on the start point.
    const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(rt.count))));
    const double spacing = g.get_double("spacing"), jitter = g.get_double("jitter");
    SplitMix rng(seed_ * 0x100000001B3ULL + static_cast<uint64_t>(gi) * 7919ULL + 17ULL);
    for (int k = 0; k < rt.count; ++k) {
      const int row = k / side, col = k % side;
      const int rows = (rt.count + side - 1) / side;
      Vec3 p = rt.start + Vec3((col - (side - 1) / 2.0) * spacing, (row - (rows - 1) / 2.0) * spacing, 0.0);
      for (int a = 0; a < 3; ++a) p[a] += jitter * (2.0 * rng.uniform() - 1.0);
      RobotState x;
      x.p = p;
      states_.push_back(x);
      group_of_.push_back(gi);
      controllers_.emplace_back();  // built after the start checks
    }
    groups_.push_back(std::move(rt));
    ++gi;
  }

  const size_t n = states_.size();
  // Start checks: inside the arena, outside obstacles, not overlapping.
  for (size_t i = 0; i < n; ++i) {
    const GroupRuntime& g = groups_[static_cast<size_t>(group_of_[i])];
    const Vec3& p = states_[i].p;
    const Params& gp = s.get_records("groups")[static_cast<size_t>(group_of_[i])];
    if (!((p.array() >= arena_min_.array()).all() && (p.array() <= arena_max_.array()).all()))
      gp.fail("start", "robot " + std::to_string(i - static_cast<size_t>(g.first)) + " of group " + g.name +
                           " starts outside the arena; move the start or reduce count/spacing");
    if (world_->clearance(p) <= limits_.radius)
      gp.fail("start", "robot " + std::to_string(i - static_cast<size_t>(g.first)) + " of group " + g.name +
                           " starts inside or touching an obstacle (clearance " + std::to_string(world_->clearance(p)) + " m)");
    for (size_t j = 0; j < i; ++j)
      if ((states_[j].p - p).norm() <= 2 * limits_.radius)
        gp.fail("start", "robots " + std::to_string(j) + " and " + std::to_string(i) + " overlap at the start");
    for (const BetaPoint& b : dynamic_)
      if ((b.p - p).norm() <= limits_.radius + b.radius)
        gp.fail("start", "robot " + std::to_string(i) + " starts inside a moving obstacle");
  }
  // Controllers last: a start that cannot work is refused before one robot's
  // workspace is allocated. They learn the sizes to allocate for.
  for (size_t gk = 0; gk < groups_.size(); ++gk) {
    SceneInfo gs = contexts[gk]->scene();
    gs.robot_count = static_cast<int>(n);
    gs.max_obstacle_points = max_obstacle_points(static_cast<int>(gk));
    gs.threads = threads_;
    contexts[gk]->set_scene(std::move(gs));
  }
  for (size_t i = 0; i < n; ++i) {
    const bool build = options.only_robot >= 0 ? static_cast<int>(i) == options.only_robot : transport_ == nullptr;
    const size_t gi2 = static_cast<size_t>(group_of_[i]);
    if (build) controllers_[i] = contexts[gi2]->create<Controller>(*controller_entries[gi2]);
  }

  u_cmd_.assign(n, Vec3::Zero());
  u_applied_.assign(n, Vec3::Zero());
  u_prev_.assign(n, Vec3::Zero());
  neighbours_.resize(n);
  obstacles_.resize(n);
  cliques_.resize(n);
  agents_.resize(n);
  reports_.resize(n);
  compute_seconds_.assign(n, 0.0);
  errors_.resize(n);
  clearance_.assign(n, 0.0);
  robot_metrics_.assign(n, RobotMetrics{});
  group_metrics_.assign(groups_.size(), GroupMetrics{});
  robot_cell_.assign(n, 0);
  cell_items_.assign(n, 0);
  // Room for every perception the step loop can meet, so that it never grows
  // a buffer: a point per shape and per moving obstacle; robots of the own
  // group up to 64 and of other groups up to 128 (robots packed at the
  // lattice spacing see about 30 within r_s; a bound by every robot of the
  // scene would cost memory quadratic in N).
  for (size_t i = 0; i < n; ++i) {
    const size_t group = static_cast<size_t>(groups_[static_cast<size_t>(group_of_[i])].count);
    neighbours_[i].reserve(std::min<size_t>(group - 1, kReservedNeighbours));
    cliques_[i].reserve(std::min<size_t>(group, kReservedNeighbours + 1));
    obstacles_[i].reserve(reserved_obstacle_points(group_of_[i]));
  }

  if (!exact_sensing_) {
    others_.resize(n);
    heard_.resize(n);
    view_neighbours_.resize(n);
    view_obstacles_.resize(n);
    sensing_stats_.assign(n, SensingStats{});
    initial_ = states_;
    if (sensing_.delay_steps > 0) {
      history_.assign(n * static_cast<size_t>(sensing_.delay_steps + 1), RobotState{});
      history_u_.assign(history_.size(), Vec3::Zero());
    }
    for (size_t i = 0; i < n; ++i) {
      const size_t group = static_cast<size_t>(groups_[static_cast<size_t>(group_of_[i])].count);
      others_[i].reserve(std::min<size_t>(n - group, 2 * kReservedNeighbours));
      heard_[i].reserve(std::min<size_t>(n - 1, 2 * kReservedNeighbours));
      view_neighbours_[i].reserve(std::min<size_t>(group - 1, kReservedNeighbours));
      view_obstacles_[i].reserve(reserved_obstacle_points(group_of_[i]));
    }
  }

  cell_ = std::max(limits_.sensing_radius + max_dynamic_radius, 1e-3);
  // The grid covers the arena plus a margin; robots outside fall in the border cells.
  const Vec3 extent = arena_max_ - arena_min_;
  for (int a = 0; a < 3; ++a) cells_[a] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell_)) + 2);
  const int64_t total = static_cast<int64_t>(cells_[0]) * cells_[1] * cells_[2];
  if (total > 50'000'000) throw ConfigError(s.get_section("arena").loc, "arena", "arena too large for the neighbour grid");
  cell_start_.assign(static_cast<size_t>(total) + 1, 0);
  if (threads_ > 1) pool_ = std::make_unique<WorkerPool>(threads_);
  cell_cursor_.assign(static_cast<size_t>(total), 0);
}

Simulation::~Simulation() {
  // Controllers and references before the sources and world they may point to.
  controllers_.clear();
  groups_.clear();
  world_.reset();
  sources_.clear();
}

template <class F>
void Simulation::parallel(int n, F& f) {
  // Small flocks run on the caller: a dispatch costs more than their work.
  if (pool_ && n >= kParallelMinRobots) pool_->for_each(n, f);
  else
    for (int i = 0; i < n; ++i) f(i);
}

int Simulation::cell_index(const Vec3& p) const {
  int idx[3];
  for (int a = 0; a < 3; ++a) {
    const int c = static_cast<int>(std::floor((p[a] - arena_min_[a]) / cell_)) + 1;
    idx[a] = std::clamp(c, 0, cells_[a] - 1);
  }
  return (idx[2] * cells_[1] + idx[1]) * cells_[0] + idx[0];
}

void Simulation::moving_obstacles(double t, std::vector<BetaPoint>& out) const {
  out.resize(dynamic_.size());
  for (size_t k = 0; k < sources_.size(); ++k) {
    const int n = sources_[k]->dynamic_count();
    if (n == 0) continue;
    try {
      sources_[k]->dynamic_states(t, std::span<BetaPoint>(out.data() + dynamic_offset_[k], static_cast<size_t>(n)));
    } catch (const std::exception& e) {
      throw RunError("obstacle source '" + sources_[k]->instance_name() + "' failed at t = " + std::to_string(t) +
                     " s: " + e.what());
    }
    for (int j = 0; j < n; ++j) {
      BetaPoint& b = out[static_cast<size_t>(dynamic_offset_[k] + j)];
      b.dynamic = true;
      b.source = static_cast<int32_t>(k);
      if (!finite(b.p) || !finite(b.v) || !std::isfinite(b.radius))
        throw RunError("obstacle source '" + sources_[k]->instance_name() + "' returned a non-finite state at t = " +
                       std::to_string(t) + " s");
    }
  }
}

void Simulation::perceive() {
  ++snapshot_;
  moving_obstacles(time(), dynamic_);
  const int n = robot_count();
  if (!exact_sensing_ && sensing_.delay_steps > 0) {
    const size_t slot = static_cast<size_t>(step_ % (sensing_.delay_steps + 1)) * static_cast<size_t>(n);
    std::copy(states_.begin(), states_.end(), history_.begin() + static_cast<std::ptrdiff_t>(slot));
    std::copy(u_prev_.begin(), u_prev_.end(), history_u_.begin() + static_cast<std::ptrdiff_t>(slot));
  }
  // Counting sort of robots into grid cells.
  std::fill(cell_start_.begin(), cell_start_.end(), 0);
  for (int i = 0; i < n; ++i) {
    robot_cell_[static_cast<size_t>(i)] = cell_index(states_[static_cast<size_t>(i)].p);
    ++cell_start_[static_cast<size_t>(robot_cell_[static_cast<size_t>(i)]) + 1];
  }
  for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  // Fill in robot order so that each cell lists robots by increasing index.
  std::copy(cell_start_.begin(), cell_start_.end() - 1, cell_cursor_.begin());
  for (int i = 0; i < n; ++i)
    cell_items_[static_cast<size_t>(cell_cursor_[static_cast<size_t>(robot_cell_[static_cast<size_t>(i)])]++)] = i;

  PerceptionInput in;
  in.world = world_.get();
  in.limits = limits_;
  in.states = std::span<const RobotState>(states_.data(), states_.size());
  in.group = std::span<const int>(group_of_.data(), group_of_.size());
  in.moving = std::span<const BetaPoint>(dynamic_.data(), dynamic_.size());
  auto perceive_one = [&](int i) {
    const size_t ui = static_cast<size_t>(i);
    auto& nb = neighbours_[ui];
    auto& obs = obstacles_[ui];
    if (!exact_sensing_) others_[ui].clear();
    perception_begin(in, i, nb, obs);
    const int c = robot_cell_[ui];
    const int cx = c % cells_[0], cy = (c / cells_[0]) % cells_[1], cz = c / (cells_[0] * cells_[1]);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy, z = cz + dz;
          if (x < 0 || y < 0 || z < 0 || x >= cells_[0] || y >= cells_[1] || z >= cells_[2]) continue;
          const size_t cc = static_cast<size_t>((z * cells_[1] + y) * cells_[0] + x);
          for (int k = cell_start_[cc]; k < cell_start_[cc + 1]; ++k) {
            const int j = cell_items_[static_cast<size_t>(k)];
            if (j == i) continue;
            if (perception_consider(in, i, j, nb, obs) == Perceived::kBeta && !exact_sensing_) others_[ui].push_back(j);
          }
        }
    // Other-group robots come in grid order: the canonical sort makes the list independent of the grid.
    perception_end(in, i, nb, obs);
    clearance_[ui] = world_->clearance(states_[ui].p);
  };
  auto perceive_and_sort = [&](int i) {
    perceive_one(i);
    if (!exact_sensing_) {
      perceive_view(i);
      sort_beta_points(view_obstacles_[static_cast<size_t>(i)]);
    }
  };
  parallel(n, perceive_and_sort);
  for (int i = 0; i < n; ++i) {
    const size_t ui = static_cast<size_t>(i);
    const auto& obs = exact_sensing_ ? obstacles_[ui] : view_obstacles_[ui];
    agents_[ui].id = i;
    agents_[ui].state = states_[ui];
    agents_[ui].u_prev = u_prev_[ui];
    agents_[ui].obstacles = std::span<const BetaPoint>(obs.data(), obs.size());
  }
  // A heard neighbour carries the obstacles it perceives itself (what it would share).
  if (!exact_sensing_)
    for (int i = 0; i < n; ++i)
      for (Agent& a : view_neighbours_[static_cast<size_t>(i)]) a.obstacles = agents_[static_cast<size_t>(a.id)].obstacles;
}

// Robot i's view of the others: each robot in reach is heard (state measured
// delay_steps ago, plus noise) unless its packet is lost this step; then the
// last state received is used while it is younger than max_age. Static
// closest points come from the map and stay exact.
void Simulation::perceive_view(int i) {
  const size_t ui = static_cast<size_t>(i);
  const int n = robot_count();
  const int d = sensing_.delay_steps;
  const double rc = limits_.radius;
  SensingStats& st = sensing_stats_[ui];
  auto& heard = heard_[ui];
  auto& vnb = view_neighbours_[ui];
  auto& vobs = view_obstacles_[ui];
  vnb.clear();
  vobs.clear();
  for (const BetaPoint& b : obstacles_[ui])
    if (!b.dynamic) vobs.push_back(b);
  auto hear = [&](int j, RobotState& x, Vec3& u, double& age) {
    const size_t uj = static_cast<size_t>(j);
    if (sensing_.packet_loss == 0.0 || noise_.uniform(step_, i, j, 7) >= sensing_.packet_loss) {
      if (d == 0) {
        x = states_[uj];
        u = u_prev_[uj];
      } else if (step_ < d) {  // before t = 0 the robots hovered at their start
        x = initial_[uj];
        u = Vec3::Zero();
      } else {
        const size_t slot = static_cast<size_t>((step_ - d) % (d + 1)) * static_cast<size_t>(n);
        x = history_[slot + uj];
        u = history_u_[slot + uj];
      }
      if (sensing_.position_noise > 0) x.p += sensing_.position_noise * noise_.gaussian3(step_, i, j, 0);
      if (sensing_.velocity_noise > 0) x.v += sensing_.velocity_noise * noise_.gaussian3(step_, i, j, 3);
      age = d * dt_;
      ++st.heard;
      if (sensing_.packet_loss > 0.0) {
        auto it = std::find_if(heard.begin(), heard.end(), [j](const Heard& h) { return h.id == j; });
        if (it == heard.end()) it = heard.insert(heard.end(), Heard{});
        *it = Heard{j, step_ - d, x, u};
      }
    } else {
      ++st.lost;
      auto it = std::find_if(heard.begin(), heard.end(), [j](const Heard& h) { return h.id == j; });
      if (it == heard.end() || (step_ - it->stamp) * dt_ > sensing_.max_age + 1e-9) {
        ++st.dropped;
        return false;
      }
      ++st.held;
      x = it->state;
      u = it->u_prev;
      age = static_cast<double>(step_ - it->stamp) * dt_;
    }
    st.sum_age += age;
    st.max_age = std::max(st.max_age, age);
    if (sensing_.extrapolate) x.p += age * x.v;  // what a robot would do with a stamped message
    return true;
  };
  RobotState x;
  Vec3 u;
  double age = 0.0;
  for (int j : neighbours_[ui])
    if (hear(j, x, u, age)) {
      Agent a;
      a.id = j;
      a.state = x;
      a.u_prev = u;
      a.age = age;
      vnb.push_back(a);
    }
  for (int j : others_[ui])
    if (hear(j, x, u, age)) {
      BetaPoint b;
      b.p = x.p;
      b.v = x.v;
      b.radius = rc;
      b.dynamic = true;
      b.source = -1;
      b.age = age;
      vobs.push_back(b);
    }
  const Vec3& p = states_[ui].p;
  for (size_t k = 0; k < dynamic_.size(); ++k) {
    BetaPoint b = dynamic_[k];
    if ((b.p - p).norm() > limits_.sensing_radius + b.radius) continue;
    if (sensing_.obstacle_noise) {
      const int key = n + static_cast<int>(k);  // moving obstacles draw after the robots
      if (sensing_.position_noise > 0) b.p += sensing_.position_noise * noise_.gaussian3(step_, i, key, 0);
      if (sensing_.velocity_noise > 0) b.v += sensing_.velocity_noise * noise_.gaussian3(step_, i, key, 3);
    }
    vobs.push_back(b);
  }
  // Forget what is too old to be used again (keeps the list short).
  if (sensing_.packet_loss > 0.0)
    heard.erase(std::remove_if(heard.begin(), heard.end(),
                               [&](const Heard& h) { return (step_ - h.stamp) * dt_ > sensing_.max_age + 1e-9; }),
                heard.end());
}

void Simulation::build_clique(int i) {
  const size_t ui = static_cast<size_t>(i);
  auto& clique = cliques_[ui];
  clique.clear();
  clique.push_back(agents_[ui]);
  if (exact_sensing_)
    for (int j : neighbours_[ui]) clique.push_back(agents_[static_cast<size_t>(j)]);
  else
    for (const Agent& a : view_neighbours_[ui]) clique.push_back(a);
}

std::span<const Agent> Simulation::clique(int i) {
  build_clique(i);
  const auto& c = cliques_[static_cast<size_t>(i)];
  return {c.data(), c.size()};
}

SensingStats Simulation::sensing_stats() const {
  SensingStats total;
  for (const SensingStats& s : sensing_stats_) total.add(s);
  return total;
}

void Simulation::control() {
  const int n = robot_count();
  const double t = time();
  const auto wall0 = std::chrono::steady_clock::now();
  auto control_one = [&](int i) {
    const size_t ui = static_cast<size_t>(i);
    build_clique(i);
    const auto& clique = cliques_[ui];
    Observation obs;
    obs.t = t;
    obs.dt = dt_;
    obs.step = step_;
    obs.limits = limits_;
    obs.clique = std::span<const Agent>(clique.data(), clique.size());
    obs.reference = groups_[static_cast<size_t>(group_of_[ui])].reference.get();
    obs.snapshot = exact_sensing_ ? snapshot_ : 0;
    reports_[ui] = ControlReport{};
    errors_[ui].clear();
    const auto t0 = std::chrono::steady_clock::now();
    try {
      u_cmd_[ui] = controllers_[ui]->compute(obs, reports_[ui]);
      if (!finite(u_cmd_[ui])) errors_[ui] = "returned a non-finite control";
    } catch (const std::exception& e) {
      errors_[ui] = std::string("threw: ") + e.what();
    } catch (...) {
      errors_[ui] = "threw an unknown exception";
    }
    compute_seconds_[ui] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  parallel(n, control_one);
  sum_control_wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  account_control(t);
}

// Faults, budget and counters of the step's controls (from this process or a transport).
void Simulation::account_control(double t) {
  const int n = robot_count();
  for (int i = 0; i < n; ++i) {
    const size_t ui = static_cast<size_t>(i);
    if (!errors_[ui].empty()) {
      const GroupRuntime& g = groups_[static_cast<size_t>(group_of_[ui])];
      throw RunError("controller '" + g.controller_type + "' " + errors_[ui] + " (" +
                     where(g, i, step_, t) + ")");
    }
    if (control_budget_ > 0.0 && compute_seconds_[ui] > control_budget_) {
      ++over_budget_steps_;
      const GroupRuntime& g = groups_[static_cast<size_t>(group_of_[ui])];
      const std::string msg = "controller '" + g.controller_type + "' took " +
                              std::to_string(compute_seconds_[ui] * 1e3) + " ms, over time.control_budget " +
                              std::to_string(control_budget_ * 1e3) + " ms (" + where(g, i, step_, t) + ")";
      if (fail_over_budget_) throw RunError(msg);
      if (!warned_budget_) {
        std::cerr << "warning: " << msg << "; further overruns are counted in metrics.json\n";
        warned_budget_ = true;
      }
    }
    sum_compute_ += compute_seconds_[ui];
    sum_candidates_ += reports_[ui].candidates;
    sum_iterations_ += reports_[ui].iterations;
    sum_energy_ += reports_[ui].energy_evaluations;
    sum_reused_ += reports_[ui].reused_evaluations;
    max_iterations_ = std::max(max_iterations_, reports_[ui].iterations);
  }
  ++control_steps_;
}

Vec3 Simulation::compute_control(int i, ControlReport& report) {
  const size_t ui = static_cast<size_t>(i);
  build_clique(i);
  const auto& clique = cliques_[ui];
  Observation obs;
  obs.t = time();
  obs.dt = dt_;
  obs.step = step_;
  obs.limits = limits_;
  obs.clique = std::span<const Agent>(clique.data(), clique.size());
  obs.reference = groups_[static_cast<size_t>(group_of_[ui])].reference.get();
  report = ControlReport{};
  return controllers_[ui]->compute(obs, report);
}

void Simulation::integrate() {
  const int n = robot_count();
  for (int i = 0; i < n; ++i) {
    const size_t ui = static_cast<size_t>(i);
    const PlantStep s = plant_step(states_[ui], u_cmd_[ui], dt_, limits_.u_max, limits_.v_max);
    robot_metrics_[ui].L += (s.next.p - states_[ui].p).norm();
    robot_metrics_[ui].sum_u_cmd += s.u_saturated.norm();
    robot_metrics_[ui].sum_u_applied += s.u_applied.norm();
    u_cmd_[ui] = s.u_saturated;
    u_applied_[ui] = s.u_applied;
    u_prev_[ui] = s.u_applied;
    states_[ui] = s.next;
    if (!finite(s.next.p) || !finite(s.next.v)) {
      const GroupRuntime& g = groups_[static_cast<size_t>(group_of_[ui])];
      throw RunError("state became non-finite (" + where(g, i, step_ + 1, time() + dt_) + ")");
    }
  }
}

void Simulation::accumulate_metrics() {
  const int n = robot_count();
  const double t = time();
  const double rc = limits_.radius;
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    const GroupRuntime& g = groups_[gi];
    const ReferenceSample ref = g.reference->sample(t);
    GroupMetrics& gm = group_metrics_[gi];
    Vec3 centroid = Vec3::Zero();
    double dev = 0.0, worst = 0.0;
    for (int k = 0; k < g.count; ++k) {
      const size_t i = static_cast<size_t>(g.first + k);
      centroid += states_[i].p;
      dev += (states_[i].p - ref.p).norm();
      worst = std::max(worst, (states_[i].p - g.goal).norm());
      // Steady state: moving with the reference and no obstacle in sight.
      if (!neighbours_[i].empty() && obstacles_[i].empty() && (states_[i].v - ref.v).norm() < steady_tol_) {
        double nn = std::numeric_limits<double>::infinity();
        for (int j : neighbours_[i]) nn = std::min(nn, (states_[static_cast<size_t>(j)].p - states_[i].p).norm());
        gm.sum_steady_nn += nn;
        ++gm.steady_samples;
      }
    }
    centroid /= g.count;
    gm.sum_r_dev += dev / g.count;
    gm.sum_centroid_dev += (centroid - ref.p).norm();
    if (gm.time_to_goal < 0 && (centroid - g.goal).norm() <= centroid_tol_ && worst <= robot_tol_) gm.time_to_goal = t;
  }
  for (int i = 0; i < n; ++i) {
    const size_t ui = static_cast<size_t>(i);
    RobotMetrics& m = robot_metrics_[ui];
    const Vec3& p = states_[ui].p;
    double inter = std::numeric_limits<double>::infinity();
    for (int j : neighbours_[ui]) inter = std::min(inter, (states_[static_cast<size_t>(j)].p - p).norm());
    double dyn = std::numeric_limits<double>::infinity();
    bool dyn_violation = false;
    for (const BetaPoint& b : obstacles_[ui])
      if (b.dynamic) {
        const double d = (b.p - p).norm();
        dyn = std::min(dyn, d);
        dyn_violation = dyn_violation || d <= rc + b.radius;
      }
    const double stat = clearance_[ui];
    const bool outside = !((p.array() >= arena_min_.array()).all() && (p.array() <= arena_max_.array()).all());
    m.r_inter_min = std::min(m.r_inter_min, inter);
    m.r_dynamic_min = std::min(m.r_dynamic_min, dyn);
    m.r_static_min = std::min(m.r_static_min, stat);
    const bool viol[4] = {inter <= 2 * rc, stat <= rc, dyn_violation, outside};
    const double dist[4] = {inter, stat, dyn, 0.0};
    for (int r = 0; r < 4; ++r) {
      if (r < 3) rules_[r].min_distance = std::min(rules_[r].min_distance, dist[r]);
      if (viol[r]) {
        ++rules_[r].robot_steps;
        if (!m.in_violation[r]) ++rules_[r].events;
      }
      m.in_violation[r] = viol[r];
    }
  }
  ++metric_samples_;
}

void Simulation::step() {
  if (only_robot_ >= 0)
    throw RunError("this simulation holds one robot's controller only (a node) and cannot be stepped");
  perceive();
  accumulate_metrics();
  if (transport_) {
    const int n = robot_count();
    const auto wall0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      reports_[static_cast<size_t>(i)] = ControlReport{};
      compute_seconds_[static_cast<size_t>(i)] = 0.0;
      errors_[static_cast<size_t>(i)].clear();
    }
    transport_->commands(*this, std::span<Vec3>(u_cmd_.data(), u_cmd_.size()),
                         std::span<ControlReport>(reports_.data(), reports_.size()),
                         std::span<double>(compute_seconds_.data(), compute_seconds_.size()));
    for (int i = 0; i < n; ++i)
      if (!finite(u_cmd_[static_cast<size_t>(i)])) errors_[static_cast<size_t>(i)] = "returned a non-finite control";
    sum_control_wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    account_control(time());
  } else {
    control();
  }
  integrate();
  ++step_;
}

void Simulation::finish() {
  perceive();
  accumulate_metrics();
}

}  // namespace gibbsflock
