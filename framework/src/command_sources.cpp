#include "gibbsflock/command_sources.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

#include "gibbsflock/metrics.hpp"
#include "gibbsflock/simulator.hpp"

namespace gibbsflock {

CommandSource::~CommandSource() = default;
StepObserver::~StepObserver() = default;
CommandTransport::~CommandTransport() = default;

std::string robot_at(const GroupRuntime& g, int robot, int64_t step, double t) {
  std::ostringstream os;
  os << "group " << g.name << ", robot " << robot << " (#" << (robot - g.first) << " of the group), step " << step
     << " (t = " << t << " s)";
  return os.str();
}

InProcessControllers::InProcessControllers(const SceneRuntime& scene, RobotLoop& loop) : loop_(loop) {
  // Controllers last: they learn the sizes to allocate for from the built scene.
  controllers_.reserve(static_cast<size_t>(scene.robot_count()));
  for (int i = 0; i < scene.robot_count(); ++i) controllers_.push_back(scene.make_controller(i));
}

void InProcessControllers::commands(Simulation& sim, const CommandBatch& out) {
  auto control_one = [&](int i) {
    const size_t ui = static_cast<size_t>(i);
    const Observation obs = sim.observation(i);
    out.reports[ui] = ControlReport{};
    out.errors[ui].clear();
    const auto t0 = std::chrono::steady_clock::now();
    try {
      out.u[ui] = controllers_[ui]->compute(obs, out.reports[ui]);
      if (!out.u[ui].allFinite()) out.errors[ui] = "returned a non-finite control";
    } catch (const std::exception& e) {
      out.errors[ui] = std::string("threw: ") + e.what();
    } catch (...) {
      out.errors[ui] = "threw an unknown exception";
    }
    out.compute_seconds[ui] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  loop_(sim.robot_count(), control_one);
}

void TransportCommands::commands(Simulation& sim, const CommandBatch& out) {
  for (size_t i = 0; i < out.u.size(); ++i) {
    out.reports[i] = ControlReport{};
    out.compute_seconds[i] = 0.0;
    out.errors[i].clear();
  }
  transport_.commands(sim, out.u, out.reports, out.compute_seconds);
  for (size_t i = 0; i < out.u.size(); ++i)
    if (!out.u[i].allFinite()) out.errors[i] = "returned a non-finite control";
}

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
