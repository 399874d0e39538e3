#include "gibbsflock/scene_runtime.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "gibbsflock/splitmix.hpp"
#include "gibbsflock/static_world.hpp"

namespace gibbsflock {

namespace {

// Deterministic uniform draws in [0, 1): a splitmix64 stream.
struct SplitMix {
  uint64_t s;
  explicit SplitMix(uint64_t seed) : s(seed) {}
  double uniform() {
    const uint64_t z = splitmix64(s);
    s += kSplitMixGamma;
    return unit_double(z);
  }
};

// The lattice of lattice_offset(), with seeded jitter.
void start_lattice(const Params& g, const GroupRuntime& rt, uint64_t seed, int group_index,
                   std::vector<RobotState>& out) {
  const double spacing = g.get_double("spacing"), jitter = g.get_double("jitter");
  SplitMix rng(seed * 0x100000001B3ULL + static_cast<uint64_t>(group_index) * 7919ULL + 17ULL);
  for (int k = 0; k < rt.count; ++k) {
    Vec3 p = rt.start + lattice_offset(k, rt.count, spacing);
    for (int a = 0; a < 3; ++a) p[a] += jitter * (2.0 * rng.uniform() - 1.0);
    RobotState x;
    x.p = p;
    out.push_back(x);
  }
}

}  // namespace

// Rows of ceil(sqrt(count)) robots, the last row possibly short; rows and columns centred on the start.
Vec3 lattice_offset(int k, int count, double spacing) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
  const int rows = (count + side - 1) / side;
  const int row = k / side, col = k % side;
  return Vec3((col - (side - 1) / 2.0) * spacing, (row - (rows - 1) / 2.0) * spacing, 0.0);
}

double lattice_radius(int count, double spacing) {
  double r = 0.0;
  for (int k = 0; k < count; ++k) r = std::max(r, lattice_offset(k, count, spacing).norm());
  return r;
}

SceneRuntime::SceneRuntime(const LoadedScene& scene, const Registry& registry, int threads, int only_group,
                           bool check_plugins)
    : registry_(registry), check_plugins_(check_plugins) {
  const Params& s = scene.params;
  read_settings(s);
  settings_.info.scene_dir = scene.dir;
  SceneInfo info = settings_.info;
  // Obstacles first: the world is what planners and start checks need.
  build_obstacles(s, info);
  build_groups(s, info, only_group);
  check_start(s);
  // Controllers learn the sizes to allocate for.
  for (size_t gk = 0; gk < groups_.size(); ++gk) {
    SceneInfo gs = contexts_[gk]->scene();
    gs.robot_count = robot_count();
    gs.max_obstacle_points = max_obstacle_points(static_cast<int>(gk));
    gs.threads = std::max(1, threads);
    contexts_[gk]->set_scene(std::move(gs));
  }
  SceneInfo sensing = info;
  sensing.robot_count = robot_count();
  sensing.threads = std::max(1, threads);
  sensing_context_ = std::make_unique<HostBuildContext>(registry_, std::move(sensing));
  sensing_entry_ = &s.get_plugin("sensing");
}

SceneRuntime::~SceneRuntime() {
  // References before the sources and world they may point to.
  groups_.clear();
  world_.reset();
  sources_.clear();
}

void SceneRuntime::read_settings(const Params& s) {
  SceneSettings& o = settings_;
  SceneInfo& info = o.info;
  info.scene_name = s.get_string("name");
  info.seed = static_cast<uint64_t>(s.get_int("seed"));
  const Params& time = s.get_section("time");
  info.dt = time.get_double("dt");
  info.duration = time.get_double("duration");
  o.total_steps = static_cast<int64_t>(std::llround(info.duration / info.dt));
  o.control_budget = time.get_double("control_budget");
  o.fail_over_budget = time.get_string("over_budget") == "fail";
  const Params& robot = s.get_section("robot");
  info.limits = Limits{robot.get_double("radius"), robot.get_double("v_max"), robot.get_double("u_max"),
                    robot.get_double("sensing_radius")};
  const Params& arena = s.get_section("arena");
  info.arena_min = arena.get_vec3("min");
  info.arena_max = arena.get_vec3("max");
  o.arena_loc = arena.loc;
  const Params& success = s.get_section("success");
  o.centroid_tolerance = success.get_double("centroid_tolerance");
  o.robot_tolerance = success.get_double("robot_tolerance");
  o.lattice_margin = success.get_double("lattice_margin");
  o.steady_tolerance = s.get_section("metrics").get_double("steady_velocity_tolerance");
  o.record_every = s.get_section("output").get_int("record_every");
  plant_ = Plant(info.limits.u_max, info.limits.v_max);
  info.plant = plant_;
  max_dynamic_radius_ = info.limits.radius;
}

void SceneRuntime::build_obstacles(const Params& s, SceneInfo& info) {
  HostBuildContext obstacle_ctx(registry_, info);
  std::vector<std::shared_ptr<const StaticShape>> shapes;
  std::vector<Opening> openings;
  for (const PluginEntry& e : s.get_plugins("obstacles")) {
    sources_.push_back(obstacle_ctx.create<ObstacleSource>(e));
    auto& src = *sources_.back();
    for (auto& sh : src.static_shapes()) shapes.push_back(sh);
    for (auto& o : src.openings()) openings.push_back(o);
    dynamic_offset_.push_back(static_cast<int>(moving_total_));
    moving_total_ += static_cast<size_t>(src.dynamic_count());
  }
  world_ = std::make_unique<StaticWorld>(std::move(shapes), std::move(openings), settings_.info.arena_min,
                                         settings_.info.arena_max);
  info.world = world_.get();
  std::vector<BetaPoint> moving;
  moving_obstacles(0.0, moving);
  for (const BetaPoint& b : moving) max_dynamic_radius_ = std::max(max_dynamic_radius_, b.radius);
}

void SceneRuntime::build_groups(const Params& s, const SceneInfo& info, int only_group) {
  int gi = 0;
  for (const Params& g : s.get_records("groups")) {
    GroupRuntime rt;
    rt.name = g.get_string("name");
    rt.first = robot_count();
    rt.count = static_cast<int>(g.get_int("count"));
    rt.start = g.get_vec3("start");
    rt.goal = g.get_vec3("goal");
    rt.lattice_radius = lattice_radius(rt.count, g.get_double("spacing"));
    rt.goal_tolerance = std::max(settings_.robot_tolerance, rt.lattice_radius + settings_.lattice_margin);
    SceneInfo ginfo = info;
    ginfo.group = rt.name;
    ginfo.group_index = gi;
    ginfo.group_count = rt.count;
    ginfo.start = rt.start;
    ginfo.goal = rt.goal;
    contexts_.push_back(std::make_unique<HostBuildContext>(registry_, ginfo));
    contexts_.back()->set_check_plugins(check_plugins_);
    // A robot's node builds only its own group's reference.
    const auto r0 = std::chrono::steady_clock::now();
    if (only_group < 0 || only_group == gi) rt.reference = contexts_.back()->create<Reference>(g.get_plugin("reference"));
    rt.reference_build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    const PluginEntry& ce = g.get_plugin("controller");
    controller_entries_.push_back(&ce);
    rt.controller_type = ce.type;
    start_lattice(g, rt, settings_.info.seed, gi, start_);
    group_of_.insert(group_of_.end(), static_cast<size_t>(rt.count), gi);
    groups_.push_back(std::move(rt));
    ++gi;
  }
}

// Inside the arena, outside obstacles, not overlapping: a start that cannot
// work is refused before one robot's controller workspace is allocated.
void SceneRuntime::check_start(const Params& s) const {
  const double rc = settings_.info.limits.radius;
  std::vector<BetaPoint> moving;
  moving_obstacles(0.0, moving);
  const size_t n = start_.size();
  for (size_t i = 0; i < n; ++i) {
    const GroupRuntime& g = groups_[static_cast<size_t>(group_of_[i])];
    const Vec3& p = start_[i].p;
    const Params& gp = s.get_records("groups")[static_cast<size_t>(group_of_[i])];
    const std::string robot = "robot " + std::to_string(i - static_cast<size_t>(g.first)) + " of group " + g.name;
    const SceneInfo& arena = settings_.info;
    if (!((p.array() >= arena.arena_min.array()).all() && (p.array() <= arena.arena_max.array()).all()))
      gp.fail("start", robot + " starts outside the arena; move the start or reduce count/spacing");
    if (world_->clearance(p) <= rc)
      gp.fail("start", robot + " starts inside or touching an obstacle (clearance " +
                           std::to_string(world_->clearance(p)) + " m)");
    for (size_t j = 0; j < i; ++j)
      if ((start_[j].p - p).norm() <= 2 * rc)
        gp.fail("start", "robots " + std::to_string(j) + " and " + std::to_string(i) + " overlap at the start");
    for (const BetaPoint& b : moving)
      if ((b.p - p).norm() <= rc + b.radius)
        gp.fail("start", "robot " + std::to_string(i) + " starts inside a moving obstacle");
  }
}

int SceneRuntime::max_obstacle_points(int g) const {
  return static_cast<int>(world_->shapes().size() + moving_total_) + robot_count() -
         groups_[static_cast<size_t>(g)].count;
}

Owned<Controller> SceneRuntime::make_controller(int i) const {
  const size_t g = static_cast<size_t>(group_of_[static_cast<size_t>(i)]);
  return contexts_[g]->create<Controller>(*controller_entries_[g]);
}

Owned<SensingModel> SceneRuntime::make_sensing_model() const {
  return sensing_context_->create<SensingModel>(*sensing_entry_);
}

void SceneRuntime::moving_obstacles(double t, std::vector<BetaPoint>& out) const {
  out.resize(moving_total_);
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
      if (!b.p.allFinite() || !b.v.allFinite() || !std::isfinite(b.radius))
        throw RunError("obstacle source '" + sources_[k]->instance_name() + "' returned a non-finite state at t = " +
                       std::to_string(t) + " s");
    }
  }
}

}  // namespace gibbsflock
