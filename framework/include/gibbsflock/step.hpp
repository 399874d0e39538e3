// The seams of one simulation step (simulator.hpp runs them in order):
//   world -> perception -> sensing model -> command source -> plant -> step observers.
// A command source decides where the step's commands come from (the
// in-process controllers, one robot's node per robot, a transport to other
// processes); a step observer reads each finished step (metrics, recorder,
// progress, time budget). Neither knows a potential, sampler, obstacle shape
// or control law.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/types.hpp"

namespace gibbsflock {

class Simulation;
class SceneRuntime;

// The truth at one instant, from the simulator's own perception: the metrics
// read it, and with exact sensing it is what the controllers see.
struct Perception {
  double t = 0.0;
  std::vector<std::vector<int>> neighbours;       // same-group robots within r_s, by index
  std::vector<std::vector<BetaPoint>> obstacles;  // static closest points, other-group robots, moving obstacles
  std::vector<std::vector<int>> others;           // other-group robots within reach (kept for a sensing model)
  std::vector<double> clearance;                  // signed distance to the nearest static surface
  std::vector<BetaPoint> moving;                  // every moving obstacle at t
};

// Every robot's commands of a step (index = robot), written by a command source.
struct CommandBatch {
  std::span<Vec3> u;                   // commanded acceleration (the plant saturates it)
  std::span<ControlReport> reports;    // what each controller reported (zero if unknown)
  std::span<double> compute_seconds;   // wall time of each controller (0 if unknown)
  std::span<std::string> errors;       // non-empty: robot i's controller failed ("threw: ...")
};

// Where a simulation without a transport gets its commands (command_sources.hpp):
// one controller object per robot, or one RobotNode per robot (node.hpp: what
// each robot's process computes, fed the true states in this process).
enum class CommandSourceKind { kInProcess, kNodes };

class CommandSource {
 public:
  virtual ~CommandSource();
  virtual std::string name() const = 0;
  // Once, after the simulation is built and before its first step.
  virtual void start(const Simulation& sim) { (void)sim; }
  // The commands of the current step, sim.step_index(), for every robot.
  virtual void commands(Simulation& sim, const CommandBatch& out) = 0;
  // Once, after the last step, whether the run completed or failed.
  virtual void stop(const Simulation& sim) { (void)sim; }
  // Robot i's command from the last perception as the robot alone computes it
  // (no work shared with its group), leaving the simulation's state as it is:
  // Simulation::compute_control, for benchmarks. Throws RunError where the
  // source cannot (the default: a transport's commands come from elsewhere).
  virtual Vec3 compute_one(Simulation& sim, int i, ControlReport& report);
};

// A finished step k: the state at t = k dt (`before`) and its perception, the
// commands, and the state at t + dt (`after`).
struct StepView {
  int64_t step = 0;
  double t = 0.0;
  double dt = 0.0;
  std::span<const RobotState> before, after;
  std::span<const Vec3> u_cmd;      // after saturation at u_max
  std::span<const Vec3> u_applied;  // what the plant applied (v_max included)
  const Perception* truth = nullptr;
  std::span<const ControlReport> reports;
  std::span<const double> compute_seconds;
};

class StepObserver {
 public:
  virtual ~StepObserver();
  virtual void on_step(const Simulation& sim, const StepView& step) = 0;
  // After the last step: the final state (t = steps dt) and its perception.
  virtual void on_finish(const Simulation& sim, std::span<const RobotState> final_states, const Perception& truth) {
    (void)sim, (void)final_states, (void)truth;
  }
};

}  // namespace gibbsflock
