// The command sources the host ships (step.hpp): every robot's controller in
// this process, or a transport that gets the commands from elsewhere.
#pragma once
#include <memory>
#include <vector>

#include "gibbsflock/controller.hpp"
#include "gibbsflock/step.hpp"
#include "gibbsflock/transport.hpp"
#include "gibbsflock/worker_pool.hpp"

namespace gibbsflock {

class SceneRuntime;
class MetricsAccumulator;

// One controller object per robot, computed in parallel from each robot's observation.
class InProcessControllers : public CommandSource {
 public:
  InProcessControllers(const SceneRuntime& scene, RobotLoop& loop);
  std::string name() const override { return "in-process"; }
  void commands(Simulation& sim, const CommandBatch& out) override;
  Controller& controller(int i) const { return *controllers_[static_cast<size_t>(i)]; }

 private:
  RobotLoop& loop_;
  std::vector<Owned<Controller>> controllers_;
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

// time.control_budget: counts (or fails on) robot-steps whose control took longer.
class ControlBudget : public StepObserver {
 public:
  ControlBudget(const SceneRuntime& scene, MetricsAccumulator& metrics);
  void on_step(const Simulation& sim, const StepView& step) override;

 private:
  const SceneRuntime& scene_;
  MetricsAccumulator& metrics_;
  bool warned_ = false;
};

}  // namespace gibbsflock
