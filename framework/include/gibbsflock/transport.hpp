// The transport seam: where the commands of a step come from. Without one
// (in-process, the default) every robot's controller object runs in this
// process. A transport gets them from elsewhere: framework/dds publishes the
// states over Cyclone DDS and collects the commands of one process per robot
// (docs/distributed.md). The simulator keeps the physics, clock, metrics and
// recorder either way; a transport knows no control law.
#pragma once
#include <span>
#include <string>

#include "gibbsflock/types.hpp"

namespace gibbsflock {

class Simulation;

class CommandTransport {
 public:
  virtual ~CommandTransport();
  virtual std::string name() const = 0;
  // Once, after the simulation is built and before its first step (e.g. waits for every robot's node).
  virtual void start(const Simulation& sim) { (void)sim; }
  // The commands of the current step, sim.step_index(): sim.states() is the state at this step and
  // sim.u_prev() every robot's last applied control. Writes u[i] for every robot; may fill report[i]
  // and compute_seconds[i] with what robot i's controller reported (zero otherwise).
  virtual void commands(const Simulation& sim, std::span<Vec3> u, std::span<ControlReport> report,
                        std::span<double> compute_seconds) = 0;
  // Once, after the last step, whether the run completed or failed (e.g. tells the nodes to stop).
  virtual void stop(const Simulation& sim) { (void)sim; }
  // A JSON object for metrics.json's "transport" key (empty: none).
  virtual std::string stats_json() const { return ""; }
};

}  // namespace gibbsflock
