#include "gibbsflock/command_sources.hpp"

#include <chrono>
#include <cmath>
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

namespace {
// Robot i's controller on its observation, into the batch: its command, report and
// wall time, or why it failed (the simulation then ends the run before the plant).
void control_into(Controller& controller, const Observation& obs, const CommandBatch& out, size_t i) {
  out.reports[i] = ControlReport{};
  out.errors[i].clear();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    out.u[i] = controller.compute(obs, out.reports[i]);
    if (!out.u[i].allFinite()) out.errors[i] = "returned a non-finite control";
  } catch (const std::exception& e) {
    out.errors[i] = std::string("threw: ") + e.what();
  } catch (...) {
    out.errors[i] = "threw an unknown exception";
  }
  out.compute_seconds[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Vec3 CommandSource::compute_one(Simulation& sim, int i, ControlReport& report) {
  (void)sim, (void)i, (void)report;
  throw RunError("compute_control: the command source '" + name() + "' computes no robot's control in this process");
}

InProcessControllers::InProcessControllers(const SceneRuntime& scene, RobotLoop& loop, std::vector<uint8_t> skip)
    : loop_(loop) {
  // Controllers last: they learn the sizes to allocate for from the built scene.
  controllers_.reserve(static_cast<size_t>(scene.robot_count()));
  for (int i = 0; i < scene.robot_count(); ++i) {
    const bool skipped = static_cast<size_t>(i) < skip.size() && skip[static_cast<size_t>(i)];
    controllers_.push_back(skipped ? Owned<Controller>() : scene.make_controller(i));
  }
}

void InProcessControllers::commands(Simulation& sim, const CommandBatch& out) {
  auto control_one = [&](int i) {
    const size_t ui = static_cast<size_t>(i);
    if (controllers_[ui]) control_into(*controllers_[ui], sim.observation(i), out, ui);
  };
  loop_(sim.robot_count(), control_one);
}

Vec3 InProcessControllers::compute_one(Simulation& sim, int i, ControlReport& report) {
  if (!controllers_[static_cast<size_t>(i)])
    throw RunError("compute_control: robot " + std::to_string(i) + "'s commands are set from outside");
  Observation obs = sim.observation(i);
  obs.snapshot = 0;  // a robot alone: nothing shared
  report = ControlReport{};
  return controllers_[static_cast<size_t>(i)]->compute(obs, report);
}

RobotNodeCommands::RobotNodeCommands(const LoadedScene& scene, const Registry& registry, int robots, RobotLoop& loop)
    : loop_(loop) {
  nodes_.reserve(static_cast<size_t>(robots));
  for (int i = 0; i < robots; ++i) nodes_.push_back(std::make_unique<RobotNode>(scene, registry, i));
  known_.assign(static_cast<size_t>(robots), 1);
}

HeardStates RobotNodeCommands::true_states(const Simulation& sim) {
  HeardStates h;
  h.states = sim.states();
  h.u_prev = sim.u_prev();
  h.group = sim.robot_group();
  h.known = known_;
  return h;
}

void RobotNodeCommands::commands(Simulation& sim, const CommandBatch& out) {
  const HeardStates heard = true_states(sim);
  auto control_one = [&](int i) {
    const size_t ui = static_cast<size_t>(i);
    RobotNode& node = *nodes_[ui];
    Observation obs;
    try {
      obs = node.observe(sim.step_index(), heard);
    } catch (const std::exception& e) {
      out.reports[ui] = ControlReport{};
      out.compute_seconds[ui] = 0.0;
      out.errors[ui] = std::string("got no observation from its node: ") + e.what();
      return;
    }
    control_into(node.controller(), obs, out, ui);
  };
  loop_(sim.robot_count(), control_one);
}

Vec3 RobotNodeCommands::compute_one(Simulation& sim, int i, ControlReport& report) {
  if (!sim.sensing_model().exact())
    throw RunError("compute_control: a robot's node with a sensing model perceives every step once, in order");
  RobotNode& node = *nodes_[static_cast<size_t>(i)];
  const Observation obs = node.observe(sim.step_index(), true_states(sim));
  report = ControlReport{};
  return node.controller().compute(obs, report);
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

}  // namespace gibbsflock
