// One robot's controller on its own, as a robot's process runs it: it holds
// only what that robot needs (the built scene's world and its group's
// reference, its perception buffers, the scene's sensing model and its
// controller), and computes its control from the states it heard, with the
// simulator's own perception code (perception.hpp) and the same sensing
// model (sensing_model.hpp). Given the true states it returns exactly the
// in-process command, bit for bit, with any sensing model. Transport-
// independent: framework/dds feeds it.
#pragma once
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/perception.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/scene_runtime.hpp"
#include "gibbsflock/sensing.hpp"

namespace gibbsflock {

// What a robot heard of every robot (index = robot id), its own entry included.
struct HeardStates {
  std::span<const RobotState> states;
  std::span<const Vec3> u_prev;       // each robot's last applied control
  std::span<const int> group;         // group index; negative: an obstacle to every robot (e.g. a robot whose node is lost)
  std::span<const uint8_t> known;     // 0: nothing heard (or too old): not perceived
  std::span<const double> age;        // age of each state [s] (empty: all 0)
};

// Parses "GROUP/INDEX" (e.g. purple/2) into a robot index of the scene; throws
// ConfigError naming the groups and their sizes.
int parse_robot(const std::string& text, const std::vector<GroupRuntime>& groups);

class RobotNode {
 public:
  RobotNode(const LoadedScene& scene, const Registry& registry, int robot);
  ~RobotNode();

  int robot() const { return robot_; }
  int group() const { return scene_->robot_group()[static_cast<size_t>(robot_)]; }
  const GroupRuntime& group_runtime() const { return scene_->group_of_robot(robot_); }
  int robot_count() const { return scene_->robot_count(); }
  double dt() const { return scene_->settings().info.dt; }
  int64_t total_steps() const { return scene_->settings().total_steps; }
  const Limits& limits() const { return scene_->settings().info.limits; }
  // The scene as this node built it (groups, start states, world): never stepped.
  const SceneRuntime& scene() const { return *scene_; }

  // The robot's control at `step` (t = step dt) from what it heard. The robot's
  // own entry must be known. Call it once per step, in step order (a sensing
  // model keeps what it heard); with a sensing model a step not above the last
  // one throws RunError, and skipped steps (a realtime node that fell behind)
  // are recorded into the model with the heard states given. Throws RunError
  // if the controller throws.
  //
  // With an exact sensing model the clique is the perception of the heard
  // states. Otherwise the node runs the model as the simulator does, for its
  // own robot and for every robot of its group (a neighbour carries its own
  // view as its obstacles, and its view depends on what it heard before).
  Vec3 compute(int64_t step, const HeardStates& heard, ControlReport& report);
  // compute() in two halves, for a caller that runs the controller itself (RobotNodeCommands):
  // the observation at `step` from what the robot heard (the same checks and order rules;
  // valid until the next call), and the robot's controller.
  Observation observe(int64_t step, const HeardStates& heard);
  Controller& controller() { return *controller_; }
  // What this node's robot heard through the sensing model so far (zero when exact).
  const SensingStats& sensing_stats() const { return own_stats(); }

 private:
  void perceive(const PerceptionInput& in, const HeardStates& heard, int i, std::vector<int>& nb,
                std::vector<BetaPoint>& beta, std::vector<int>* others = nullptr) const;
  void perceive_exact(const PerceptionInput& in, const HeardStates& heard);
  void perceive_through_model(int64_t step, double t, const PerceptionInput& in, const HeardStates& heard);
  const SensingStats& own_stats() const;
  void record_skipped(int64_t step, const HeardStates& heard);
  int robot_;
  int64_t last_step_ = -1;
  std::unique_ptr<SceneRuntime> scene_;
  Owned<Controller> controller_;
  Owned<SensingModel> sensing_;
  std::vector<BetaPoint> moving_;
  std::vector<int> neighbours_, scratch_;
  std::vector<std::vector<BetaPoint>> beta_;  // [0]: the robot's own, then one per neighbour
  std::vector<Agent> clique_;
  // With a sensing model, per robot of the group (index - group's first): the
  // true perception from the heard states, and the view through the model.
  std::vector<std::vector<int>> truth_neighbours_, truth_others_;
  std::vector<std::vector<BetaPoint>> truth_beta_, view_beta_;
  std::vector<std::vector<Agent>> view_neighbours_;
  std::vector<SensingStats> stats_;
};

}  // namespace gibbsflock
