// The time-budget step observer: time.control_budget counts (or, with
// time.over_budget: fail, fails on) the robot-steps whose control took longer.
#pragma once
#include "gibbsflock/step.hpp"

namespace gibbsflock {

class SceneRuntime;
class MetricsAccumulator;

class ControlBudget : public StepObserver {
 public:
  ControlBudget(const SceneRuntime& scene, MetricsAccumulator& metrics);
  void on_step(const Simulation& sim, const StepView& step) override;

 private:
  const SceneRuntime& scene_;
  MetricsAccumulator& metrics_;
  bool warned_ = false;  // the first overrun is printed, the rest counted
};

}  // namespace gibbsflock
