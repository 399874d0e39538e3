// The command sources the host ships (step.hpp): every robot's controller in
// this process, every robot's node in this process, or a transport that gets
// the commands from elsewhere.
#pragma once
#include <memory>
#include <vector>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/node.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/transport.hpp"
#include "gibbsflock/worker_pool.hpp"

namespace gibbsflock {

class SceneRuntime;
class MetricsAccumulator;

// One controller object per robot, computed in parallel from each robot's observation; robots
// marked `skip` (their commands come from elsewhere) get no controller and are left alone.
class InProcessControllers : public CommandSource {
 public:
  InProcessControllers(const SceneRuntime& scene, RobotLoop& loop, std::vector<uint8_t> skip = {});
  std::string name() const override { return "in-process"; }
  void commands(Simulation& sim, const CommandBatch& out) override;
  // Robot i's controller on the simulation's observation, with no snapshot (nothing shared).
  Vec3 compute_one(Simulation& sim, int i, ControlReport& report) override;

 private:
  RobotLoop& loop_;
  std::vector<Owned<Controller>> controllers_;  // null where skipped
};

// Every robot's command through its own RobotNode (node.hpp), fed the
// simulation's true states as if every state had been heard: what each robot's
// process computes under framework/dds, without a transport. Each node builds
// its own scene and perceives for itself (and, with a sensing model, runs the
// model for its group), so the commands equal InProcessControllers' bit for
// bit; a node shares no clique work with the others.
class RobotNodeCommands : public CommandSource {
 public:
  RobotNodeCommands(const LoadedScene& scene, const Registry& registry, int robots, RobotLoop& loop);
  std::string name() const override { return "nodes"; }
  void commands(Simulation& sim, const CommandBatch& out) override;
  // With exact sensing only: a node with a sensing model perceives every step once, in order.
  Vec3 compute_one(Simulation& sim, int i, ControlReport& report) override;
  const RobotNode& node(int i) const { return *nodes_[static_cast<size_t>(i)]; }

 private:
  HeardStates true_states(const Simulation& sim);
  RobotLoop& loop_;
  std::vector<std::unique_ptr<RobotNode>> nodes_;
  std::vector<uint8_t> known_;  // every robot heard
};

// The commands from a CommandTransport (framework/dds: one process per robot).
class TransportCommands : public CommandSource {
 public:
  explicit TransportCommands(CommandTransport& transport) : transport_(transport) {}
  std::string name() const override { return transport_.name(); }
  void start(const Simulation& sim) override { transport_.start(sim); }
  void commands(Simulation& sim, const CommandBatch& out) override;
  void stop(const Simulation& sim) override { transport_.stop(sim); }

 private:
  CommandTransport& transport_;
};

}  // namespace gibbsflock
