// The simulation: one synchronous step is a short list of stages,
//   world (moving obstacles) -> perception -> sensing model -> command source
//   -> plant -> step observers,
// over a built scene (scene_runtime.hpp). It knows interfaces only: no
// potential, sampler, obstacle shape or control law.
#pragma once
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/perception.hpp"
#include "gibbsflock/scene_runtime.hpp"
#include "gibbsflock/sensing.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/transport.hpp"
#include "gibbsflock/worker_pool.hpp"

namespace gibbsflock {

class MetricsAccumulator;

struct SimulationOptions {
  int threads = 1;
  // Where the commands come from (not owned; it must outlive the simulation).
  // nullptr: from this process, as `commands` says.
  CommandTransport* transport = nullptr;
  // Without a transport: one controller object per robot, or one RobotNode per robot.
  CommandSourceKind commands = CommandSourceKind::kInProcess;
  // Groups (by name) whose commands are set from outside before every step (set_commands), e.g.
  // by a learning loop or a hand-written controller in another language: their robots'
  // controllers are neither built nor asked. In-process commands only.
  std::vector<std::string> external_groups = {};
  // Every sampler and energy of the in-process controllers called twice per call and compared
  // (plugin_checks.hpp): a plugin that is not a pure function of its inputs stops the run, named.
  bool check_plugins = false;
};

class Simulation {
 public:
  // Builds the scene, the stages and the command source (in-process: one controller per robot).
  // A transport with CommandSourceKind::kNodes is refused (std::invalid_argument).
  Simulation(const LoadedScene& scene, const Registry& registry, int threads);
  Simulation(const LoadedScene& scene, const Registry& registry, const SimulationOptions& options);
  ~Simulation();
  static int parallel_threshold() { return RobotLoop::kParallelMinRobots; }

  // One step: every robot's command from the current snapshot, then the plant.
  void step();
  // Perceives the current state for the coming step, once: observation(i) then shows what robot
  // i's controller is given in step(), which does not perceive again (with a sensing model a
  // second perception would draw new noise). step() calls it itself.
  void prepare_step();
  // Group g's commands for the coming step, one per robot of the group in order (saturated by
  // the plant as any command). Throws std::invalid_argument unless g is an external group
  // (SimulationOptions::external_groups) and u has one command per robot. A step of an external
  // group without its commands fails with RunError.
  void set_commands(int group, std::span<const Vec3> u);
  bool external(int group) const;
  // Perceives the final state and hands it to the observers (once, after the last step).
  void finish();
  // The command source's start (e.g. waits for every robot's node) and stop (tells them to end).
  void start_commands() { commands_->start(*this); }
  void stop_commands() { commands_->stop(*this); }
  // Observers are called in the order added, after the built-in metrics (not owned).
  void add_observer(StepObserver* observer) { observers_.push_back(observer); }

  const SceneRuntime& scene() const { return *scene_; }
  int64_t step_index() const { return step_; }
  int64_t total_steps() const { return scene_->settings().total_steps; }
  double time() const { return static_cast<double>(step_) * dt(); }
  double dt() const { return scene_->settings().info.dt; }
  int robot_count() const { return scene_->robot_count(); }
  const std::vector<RobotState>& states() const { return states_; }
  const std::vector<Vec3>& u_cmd() const { return u_cmd_; }
  const std::vector<Vec3>& u_applied() const { return u_applied_; }
  // Every robot's last applied control (what its neighbours see as u_prev; zero before the first step).
  const std::vector<Vec3>& u_prev() const { return u_prev_; }
  std::span<const int> robot_group() const { return scene_->robot_group(); }
  // Every robot's control report of the last step (candidates, sweeps, energy evaluations).
  const std::vector<ControlReport>& reports() const { return reports_; }
  const std::vector<GroupRuntime>& groups() const { return scene_->groups(); }
  const World& world() const { return scene_->world(); }
  const Limits& limits() const { return scene_->settings().info.limits; }
  int threads() const { return loop_.threads(); }
  uint64_t seed() const { return scene_->settings().info.seed; }
  const std::string& scene_name() const { return scene_->settings().info.scene_name; }
  CommandTransport* transport() const { return transport_; }
  const CommandSource& command_source() const { return *commands_; }
  const MetricsAccumulator& metrics() const { return *metrics_; }
  // The moving obstacles at time t, as perception sees them.
  void moving_obstacles(double t, std::vector<BetaPoint>& out) const { scene_->moving_obstacles(t, out); }

  // Robot i's observation at the last perception (the one place it is assembled).
  Observation observation(int i);
  // Computes robot i's control from the last perception without changing the
  // state, as a robot alone would: no work shared with the group (benchmarks;
  // step() does the real thing for every robot). CommandSource::compute_one:
  // throws RunError under a transport.
  Vec3 compute_control(int i, ControlReport& report) { return commands_->compute_one(*this, i, report); }

  // Runs perception on the current state (step() does this itself).
  void sense() { perceive(); }
  // The same-group robots within r_s of robot i at the last perception (by
  // index, true distances): the neighbours of the metrics.
  const std::vector<int>& neighbours(int i) const { return truth().neighbours[static_cast<size_t>(i)]; }
  // What robot i's controller saw at the last perception: its clique (itself
  // first, then the neighbours it heard, as heard) and its beta-points (static
  // closest points, other-group robots, moving obstacles). Equal to the truth
  // when sensing is exact.
  std::span<const Agent> clique(int i);
  std::span<const BetaPoint> perceived(int i) const;
  const Perception& truth() const { return perception_.truth(); }
  // The sensing stage: the scene's model (exact() when controllers see the truth) and what metrics.json reports of it.
  const SensingOptions& sensing() const { return sensing_.options(); }
  const SensingStage& sensing_model() const { return sensing_; }
  SensingStats sensing_stats() const { return sensing_.stats(); }
  // Robot-steps whose control exceeded time.control_budget (wall time; 0 without a budget).
  int64_t over_budget_steps() const;

 private:
  void perceive();
  void build_clique(int i);
  void command();
  void take_external_commands();
  void integrate();
  void notify(const StepView& view);

  std::unique_ptr<SceneRuntime> scene_;
  CommandTransport* transport_ = nullptr;
  RobotLoop loop_;
  SensingStage sensing_;  // before the perception stage, which keeps other-group robots only for a model
  PerceptionStage perception_;
  std::unique_ptr<CommandSource> commands_;
  std::unique_ptr<MetricsAccumulator> metrics_;
  std::unique_ptr<StepObserver> budget_;
  std::vector<StepObserver*> observers_;
  int64_t step_ = 0;
  int64_t perceived_step_ = -1;  // the step the last prepare_step() perceived for
  uint64_t snapshot_ = 0;  // counts perceptions; Observation::snapshot when sensing is exact

  std::vector<RobotState> states_, next_states_;
  std::vector<Vec3> u_cmd_, u_applied_, u_prev_;
  std::vector<ControlReport> reports_;
  std::vector<double> compute_seconds_;
  std::vector<std::string> errors_;
  std::vector<Agent> agents_;                // every robot as the controllers see it
  std::vector<std::vector<Agent>> cliques_;  // robot i's clique, reused every step
  // External groups: per group whether it is one and the step its commands were set for (-1:
  // none), per robot the commands set.
  std::vector<uint8_t> external_group_;
  std::vector<int64_t> external_set_for_;
  std::vector<Vec3> external_u_;
};

}  // namespace gibbsflock
