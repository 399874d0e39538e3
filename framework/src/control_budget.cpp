#include "gibbsflock/control_budget.hpp"

#include <iostream>
#include <string>

#include "gibbsflock/errors.hpp"
#include "gibbsflock/metrics.hpp"
#include "gibbsflock/scene_runtime.hpp"

namespace gibbsflock {

ControlBudget::ControlBudget(const SceneRuntime& scene, MetricsAccumulator& metrics)
    : scene_(scene), metrics_(metrics) {}

void ControlBudget::on_step(const Simulation& sim, const StepView& step) {
  const SceneSettings& s = scene_.settings();
  if (s.control_budget <= 0.0) return;
  for (size_t i = 0; i < step.compute_seconds.size(); ++i) {
    if (step.compute_seconds[i] <= s.control_budget) continue;
    metrics_.count_over_budget();
    const GroupRuntime& g = scene_.group_of_robot(static_cast<int>(i));
    const std::string msg = "controller '" + g.controller_type + "' took " +
                            std::to_string(step.compute_seconds[i] * 1e3) + " ms, over time.control_budget " +
                            std::to_string(s.control_budget * 1e3) + " ms (" +
                            robot_at(g, static_cast<int>(i), step.step, step.t) + ")";
    if (s.fail_over_budget) throw RunError(msg);
    if (!warned_) {
      std::cerr << "warning: " << msg << "; further overruns are counted in metrics.json\n";
      warned_ = true;
    }
  }
  (void)sim;
}

}  // namespace gibbsflock
