// The transport seam: where the commands of a step come from. Without one
// (in-process, the default) every robot's controller object runs in this
// process. A transport gets them from elsewhere: framework/dds publishes the
// states over Cyclone DDS and collects the commands of one process per robot
// (docs/distributed.md). The simulator keeps the physics, clock, metrics and
// recorder either way; a transport knows no control law.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gibbsflock/sensing_model.hpp"
#include "gibbsflock/types.hpp"

namespace gibbsflock {

class Simulation;

// ---- What a transport measured: metrics.json's "transport" block (docs/results.md) ----
// Each member is named as its key; results_json.cpp writes and reads them.

// A figure over what was counted: its mean (0 when nothing was) and its largest value.
struct MeanMax {
  double mean = 0.0, max = 0.0;
  std::optional<double> p95_of_oldest_per_command;  // state_age_ms only, when any command used a state
};

// Something that happened to a robot's link (e.g. node_lost, timeout).
struct TransportEvent {
  std::string kind;
  std::string robot;  // GROUP/INDEX
  int64_t step = 0;
  double t = 0.0;
  std::string detail;
};

struct NodeLoss {
  int64_t step = 0;
  double t = 0.0;
  std::string reason;
};

// What a robot's node reported with its commands (totals over the run).
struct NodeReport {
  int64_t states_received = 0;
  double state_rate_hz = 0.0;  // states received per second of the node's uptime
  int64_t states_used = 0, states_held = 0, states_lost = 0, robots_dropped = 0;
  MeanMax state_age_ticks, state_age_ms;  // of the other robots' states when the node used them
  std::optional<SensingStats> sensing;    // the scene's sensing model in the node (none: exact)
};

// One robot's link: its commands as the simulator received and applied them.
struct RobotLinkStats {
  std::string robot;  // GROUP/INDEX
  int64_t commands = 0, braked_steps = 0;
  std::optional<int64_t> timeouts;            // a mode that waits for every command
  std::optional<int64_t> stale_steps;         // a mode that applies the newest command while fresh enough
  std::optional<MeanMax> command_age_ticks;   // the same mode: the applied commands' ages
  MeanMax command_latency_ms;                 // publication to arrival
  std::optional<NodeLoss> lost;               // none: its node stayed
  NodeReport node;
};

// A transport that exchanges states and commands with robot nodes: what it counted.
struct LinkStats {
  std::string mode;
  int domain = 0;
  std::optional<double> timeout;               // waiting for every command: its limit [s]
  std::optional<int64_t> timeouts;             // robot-steps whose command did not come in time
  std::optional<double> rate, hold;            // on a wall-clock schedule: its rate and a command's lifetime [s]
  std::optional<int64_t> late_ticks, stale_robot_steps;
  std::optional<MeanMax> command_age_ticks;
  int robots = 0;
  double wall_seconds = 0.0, wait_per_step = 0.0;
  int64_t ticks_published = 0, states_published = 0, commands_received = 0, braked_robot_steps = 0;
  double state_publish_rate_hz = 0.0, command_rate_hz = 0.0;
  MeanMax command_latency_ms;
  int64_t lost_nodes = 0;
  double node_state_rate_hz = 0.0;  // the nodes' mean received-state rate
  int64_t states_received_by_nodes = 0, states_used = 0, states_held = 0, states_lost = 0, robots_dropped = 0;
  double loss_rate = 0.0;  // of the other robots' states received
  MeanMax state_age_ticks, state_age_ms;
  std::optional<SensingStats> sensing;  // the nodes' sensing models, summed (none: exact)
  std::vector<TransportEvent> events;
  std::vector<RobotLinkStats> per_robot;  // in robot order
};

struct TransportStats {
  std::string name;
  std::optional<LinkStats> link;  // none: the transport measures nothing (only its name is written)
};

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
  // What metrics.json's "transport" block holds.
  virtual TransportStats stats() const { return TransportStats{name(), std::nullopt}; }
};

}  // namespace gibbsflock
