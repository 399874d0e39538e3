// A scene as built objects, before anything is stepped: obstacle sources and
// the static world, each group's reference, the start lattice (checked) and
// the build contexts the controllers are made from. The simulation and a
// robot's own node (node.hpp) build the same SceneRuntime, so both see the
// same world, references and start states.
#pragma once
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/errors.hpp"
#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/plant.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/sensing_model.hpp"

namespace gibbsflock {

struct GroupRuntime {
  std::string name;
  int first = 0;  // index of its first robot
  int count = 0;
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  double lattice_radius = 0.0;  // R_g: of the start lattice (lattice_radius() below)
  // Every robot must end within this of the goal: max(robot_tolerance, R_g + lattice_margin), so a
  // flock wider than robot_tolerance can succeed at its own size.
  double goal_tolerance = 0.0;
  std::string controller_type;
  Owned<Reference> reference;
  double reference_build_seconds = 0.0;  // wall time to build the reference (planning time for planners)
};

// The start lattice: a square in the horizontal plane, centred on the group's start. Robot k's
// nominal offset from the centre (before the seeded jitter), and R_g, the largest distance of a
// nominal position from the centre (0 for one robot).
Vec3 lattice_offset(int k, int count, double spacing);
double lattice_radius(int count, double spacing);

// "group G, robot i (#k of the group), step s (t = ... s)": where a run error happened.
std::string robot_at(const GroupRuntime& g, int robot, int64_t step, double t);

// What the scene file says about time, the arena and the success rule.
struct SceneSettings {
  // What every plugin of the scene is told: name, folder, seed, dt, duration, limits, plant, arena.
  SceneInfo info;
  int64_t total_steps = 0;
  double centroid_tolerance = 0.3, robot_tolerance = 0.75, lattice_margin = 0.3, steady_tolerance = 0.02;
  double control_budget = 0.0;  // [s]; 0: none
  bool fail_over_budget = false;
  int64_t record_every = 1;
  SourceLoc arena_loc;  // where the arena is declared (for errors about its size)
};

class SceneRuntime {
 public:
  // Builds obstacles, the world, the references (all, or only `only_group`'s)
  // and the start lattice, and checks the start. Throws ConfigError.
  // check_plugins: the groups' samplers and energies are built checked (plugin_checks.hpp).
  SceneRuntime(const LoadedScene& scene, const Registry& registry, int threads, int only_group = -1,
               bool check_plugins = false);
  ~SceneRuntime();
  SceneRuntime(const SceneRuntime&) = delete;
  SceneRuntime& operator=(const SceneRuntime&) = delete;

  const SceneSettings& settings() const { return settings_; }
  const Plant& plant() const { return plant_; }
  const World& world() const { return *world_; }
  const std::vector<GroupRuntime>& groups() const { return groups_; }
  const GroupRuntime& group_of_robot(int i) const { return groups_[static_cast<size_t>(group_of_[static_cast<size_t>(i)])]; }
  std::span<const int> robot_group() const { return group_of_; }
  const std::vector<RobotState>& start_states() const { return start_; }
  int robot_count() const { return static_cast<int>(start_.size()); }
  const std::vector<Owned<ObstacleSource>>& sources() const { return sources_; }
  // Moving obstacles in the scene (over every source).
  size_t moving_count() const { return dynamic_offset_.empty() ? 0 : moving_total_; }
  double largest_moving_radius() const { return max_dynamic_radius_; }
  // The moving obstacles at time t, as perception sees them (dynamic, source = index of their obstacle source).
  void moving_obstacles(double t, std::vector<BetaPoint>& out) const;
  // The most beta-points one robot of group g can perceive in a step.
  int max_obstacle_points(int g) const;
  // Robot i's controller, built from its group's preset.
  Owned<Controller> make_controller(int i) const;
  // The scene's sensing model (`sensing:`), configured but not started; and its entry.
  Owned<SensingModel> make_sensing_model() const;
  const PluginEntry& sensing_entry() const { return *sensing_entry_; }

 private:
  void read_settings(const Params& s);
  void build_obstacles(const Params& s, SceneInfo& info);
  void build_groups(const Params& s, const SceneInfo& info, int only_group);
  void check_start(const Params& s) const;

  const Registry& registry_;
  SceneSettings settings_;
  Plant plant_;
  std::vector<Owned<ObstacleSource>> sources_;
  std::vector<int> dynamic_offset_;  // per source: offset into the moving obstacles
  size_t moving_total_ = 0;
  double max_dynamic_radius_ = 0.0;
  std::unique_ptr<World> world_;
  std::vector<GroupRuntime> groups_;
  bool check_plugins_ = false;
  std::vector<std::unique_ptr<HostBuildContext>> contexts_;  // one per group, kept for the controllers
  std::vector<const PluginEntry*> controller_entries_;
  std::unique_ptr<HostBuildContext> sensing_context_;
  const PluginEntry* sensing_entry_ = nullptr;
  std::vector<RobotState> start_;
  std::vector<int> group_of_;
};

}  // namespace gibbsflock
