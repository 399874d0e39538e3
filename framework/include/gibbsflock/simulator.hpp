// The simulator: synchronous steps of the double integrator, perception, and
// the metric accumulators. It knows interfaces only: no potential, sampler,
// obstacle shape or control law.
#pragma once
#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/obstacle.hpp"
#include "gibbsflock/reference.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/sensing.hpp"
#include "gibbsflock/transport.hpp"
#include "gibbsflock/worker_pool.hpp"

namespace gibbsflock {

// A fault during a run (a plugin threw, returned NaN/inf, a state became non-finite).
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One step of the plant: saturate |u| <= u_max, then v+ = v + dt u scaled to
// |v+| <= v_max; the position moves with the acceleration actually applied,
// u_applied = (v+ - v)/dt, so p and v stay consistent.
struct PlantStep {
  RobotState next;
  Vec3 u_saturated;
  Vec3 u_applied;
};
PlantStep plant_step(const RobotState& x, const Vec3& u, double dt, double u_max, double v_max);

struct GroupRuntime {
  std::string name;
  int first = 0;  // index of its first robot
  int count = 0;
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  std::string controller_type;
  Owned<Reference> reference;
  double reference_build_seconds = 0.0;  // wall time to build the reference (planning time for planners)
};

// Per-rule safety bookkeeping: robot-steps in violation and onsets per robot.
struct RuleCount {
  int64_t robot_steps = 0;
  int64_t events = 0;
  double min_distance = std::numeric_limits<double>::infinity();
};

struct RobotMetrics {
  double L = 0.0;
  double sum_u_cmd = 0.0;
  double sum_u_applied = 0.0;
  double r_inter_min = std::numeric_limits<double>::infinity();
  double r_static_min = std::numeric_limits<double>::infinity();
  double r_dynamic_min = std::numeric_limits<double>::infinity();
  bool in_violation[4] = {false, false, false, false};
};

struct GroupMetrics {
  double sum_r_dev = 0.0;
  double sum_centroid_dev = 0.0;
  double sum_steady_nn = 0.0;
  int64_t steady_samples = 0;
  double time_to_goal = -1.0;
};

struct SimulationOptions {
  int threads = 1;
  // Where the commands come from (not owned; it must outlive the simulation).
  // nullptr: in-process, one controller object per robot. With a transport no
  // controller is built here.
  CommandTransport* transport = nullptr;
  // A robot's own process (RobotNode): only this robot's controller and its
  // group's reference are built (the others' references stay empty), and the
  // simulation is not stepped. -1: not a node.
  int only_robot = -1;
};

class Simulation {
 public:
  enum Rule { kInterRobot = 0, kStatic = 1, kDynamic = 2, kArena = 3 };

  // Builds obstacles, the world, references and one controller per robot.
  Simulation(const LoadedScene& scene, const Registry& registry, int threads);
  Simulation(const LoadedScene& scene, const Registry& registry, const SimulationOptions& options);
  ~Simulation();
  // Robots below this count are computed on the calling thread whatever --threads says.
  static int parallel_threshold() { return kParallelMinRobots; }

  // Computes every control from the current snapshot, then integrates all robots.
  void step();
  // Evaluates metrics on the current state (called by step() before control; call once more at the end).
  void finish();

  int64_t step_index() const { return step_; }
  int64_t total_steps() const { return total_steps_; }
  double time() const { return static_cast<double>(step_) * dt_; }
  double dt() const { return dt_; }
  int robot_count() const { return static_cast<int>(states_.size()); }
  const std::vector<RobotState>& states() const { return states_; }
  const std::vector<Vec3>& u_cmd() const { return u_cmd_; }
  const std::vector<Vec3>& u_applied() const { return u_applied_; }
  // Every robot's last applied control (what its neighbours see as u_prev; zero before the first step).
  const std::vector<Vec3>& u_prev() const { return u_prev_; }
  const std::vector<int>& robot_group() const { return group_of_; }
  // Every robot's control report of the last step (candidates, sweeps, energy evaluations).
  const std::vector<ControlReport>& reports() const { return reports_; }
  const std::vector<GroupRuntime>& groups() const { return groups_; }
  const World& world() const { return *world_; }
  const Limits& limits() const { return limits_; }
  int threads() const { return threads_; }
  uint64_t seed() const { return seed_; }
  const std::string& scene_name() const { return scene_name_; }
  CommandTransport* transport() const { return transport_; }
  // The moving obstacles at time t, as perception sees them (dynamic, source = index of their obstacle source).
  void moving_obstacles(double t, std::vector<BetaPoint>& out) const;
  // Robot i's controller (only where it was built: in-process, or the node's own robot).
  Controller& controller(int i) const { return *controllers_[static_cast<size_t>(i)]; }

  // Computes robot i's control from the last perception without changing the
  // state, as a robot alone would: no work shared with the group (benchmarks;
  // step() does the real thing for every robot).
  Vec3 compute_control(int i, ControlReport& report);

  // Runs perception on the current state (step() does this itself).
  void sense() { perceive(); }
  // The same-group robots within r_s of robot i at the last perception (by
  // index, true distances): the neighbours of the metrics.
  const std::vector<int>& neighbours(int i) const { return neighbours_[static_cast<size_t>(i)]; }
  // What robot i's controller saw at the last perception: its clique (itself
  // first, then the neighbours it heard, as heard) and its beta-points (static
  // closest points, other-group robots, moving obstacles). Equal to the truth
  // when sensing is exact.
  std::span<const Agent> clique(int i);
  std::span<const BetaPoint> perceived(int i) const {
    const auto& v = exact_sensing_ ? obstacles_[static_cast<size_t>(i)] : view_obstacles_[static_cast<size_t>(i)];
    return {v.data(), v.size()};
  }
  const SensingOptions& sensing() const { return sensing_; }
  // Sum of every robot's sensing counters so far.
  SensingStats sensing_stats() const;
  // Robot-steps whose control exceeded time.control_budget (wall time; 0 without a budget).
  int64_t over_budget_steps() const { return over_budget_steps_; }

  // Metrics as JSON (call after finish()).
  std::string metrics_json(double wall_seconds) const;
  // Obstacles and openings as JSON, for figures.
  std::string scene_geometry_json() const;

 private:
  // The most beta-points one robot of group g can perceive in a step.
  int max_obstacle_points(int g) const {
    return static_cast<int>(world_->shapes().size() + dynamic_.size()) + robot_count() -
           groups_[static_cast<size_t>(g)].count;
  }
  // What the host's perception buffers reserve for a robot of group g: every
  // static and moving obstacle up to 256, and up to 128 robots of other
  // groups. Capped because these buffers are per robot: a forest of 10^4
  // trees would otherwise reserve 10^4 points for each of 10^3 robots, when
  // a robot perceives only those within r_s.
  size_t reserved_obstacle_points(int g) const {
    const size_t others = static_cast<size_t>(robot_count() - groups_[static_cast<size_t>(g)].count);
    return std::min(world_->shapes().size() + dynamic_.size(), kReservedShapePoints) +
           std::min(others, 2 * kReservedNeighbours);
  }
  static constexpr size_t kReservedNeighbours = 64;    // neighbour buffers reserved per robot (more grow them)
  static constexpr size_t kReservedShapePoints = 256;  // obstacle points reserved per robot (more grow them)
  void perceive();
  void perceive_view(int i);
  void build_clique(int i);
  void control();
  void account_control(double t);
  void integrate();
  void accumulate_metrics();
  template <class F>
  void parallel(int n, F& f);
  static constexpr int kParallelMinRobots = 16;

  const Registry& registry_;
  CommandTransport* transport_ = nullptr;
  int only_robot_ = -1;
  std::string scene_name_;
  uint64_t seed_ = 1;
  double dt_ = 0.05;
  int64_t step_ = 0;
  int64_t total_steps_ = 0;
  int threads_ = 1;
  std::unique_ptr<WorkerPool> pool_;
  Limits limits_;
  Vec3 arena_min_, arena_max_;
  double centroid_tol_ = 0.3, robot_tol_ = 0.75, steady_tol_ = 0.02;

  std::vector<Owned<ObstacleSource>> sources_;
  std::vector<int> dynamic_offset_;  // per source: offset into dynamic_
  std::vector<BetaPoint> dynamic_;   // moving obstacles at the current time
  std::unique_ptr<World> world_;
  std::vector<GroupRuntime> groups_;

  std::vector<RobotState> states_;
  std::vector<Vec3> u_cmd_, u_applied_, u_prev_;
  std::vector<int> group_of_;
  std::vector<Owned<Controller>> controllers_;

  // Perception buffers, one per robot, reused every step.
  std::vector<std::vector<int>> neighbours_;
  std::vector<std::vector<BetaPoint>> obstacles_;
  std::vector<std::vector<Agent>> cliques_;
  std::vector<Agent> agents_;
  std::vector<ControlReport> reports_;
  std::vector<double> compute_seconds_;
  std::vector<std::string> errors_;
  std::vector<double> clearance_;

  // Imperfect sensing: the perceived view beside the truth (unused when exact).
  struct Heard {
    int32_t id = -1;
    int64_t stamp = 0;  // step the state was measured at
    RobotState state;   // as heard, noise included
    Vec3 u_prev = Vec3::Zero();
  };
  SensingOptions sensing_;
  bool exact_sensing_ = true;
  SensingNoise noise_{1};
  std::vector<RobotState> history_, initial_;  // ring of the last delay+1 steps' states, robot-major per slot
  std::vector<Vec3> history_u_;
  std::vector<std::vector<int>> others_;            // other-group robots within reach (true distances)
  std::vector<std::vector<Heard>> heard_;           // last state received from each robot (with packet loss)
  std::vector<std::vector<Agent>> view_neighbours_;  // neighbours as heard
  std::vector<std::vector<BetaPoint>> view_obstacles_;
  std::vector<SensingStats> sensing_stats_;
  double control_budget_ = 0.0;
  bool fail_over_budget_ = false;
  int64_t over_budget_steps_ = 0;
  bool warned_budget_ = false;

  // Uniform grid for neighbour search (cell >= the largest perception radius).
  double cell_ = 1.0;
  Eigen::Vector3i cells_ = Eigen::Vector3i::Ones();
  std::vector<int> cell_start_, cell_cursor_, cell_items_, robot_cell_;
  int cell_index(const Vec3& p) const;

  // Metric accumulators.
  std::vector<RobotMetrics> robot_metrics_;
  std::vector<GroupMetrics> group_metrics_;
  RuleCount rules_[4];
  int64_t metric_samples_ = 0;
  int64_t control_steps_ = 0;
  double sum_compute_ = 0.0, sum_control_wall_ = 0.0;
  int64_t sum_candidates_ = 0, sum_iterations_ = 0, sum_energy_ = 0, sum_reused_ = 0, max_iterations_ = 0;
  uint64_t snapshot_ = 0;  // counts perceptions; Observation::snapshot when sensing is exact
};

}  // namespace gibbsflock
