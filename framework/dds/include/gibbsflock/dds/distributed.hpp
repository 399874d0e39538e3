// The distributed mode over Eclipse Cyclone DDS (docs/distributed.md): the
// simulator's side (a CommandTransport: physics, clock and recorder stay in
// `gibbsflock sim`), a robot's node (`gibbsflock node`) and the launcher
// (`gibbsflock launch`). No control law lives here: a node runs the robot's
// controller plugin through RobotNode.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "gibbsflock/node.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/transport.hpp"

namespace gibbsflock::dds {

enum class Mode { kLockstep, kRealtime };
Mode parse_mode(const std::string& text);  // "lockstep" | "realtime"; throws ConfigError
const char* to_string(Mode m);

// Where to talk: a DDS domain id (0-232) and a Cyclone configuration file
// (sets CYCLONEDDS_URI for this process; empty: whatever the environment says).
struct Connection {
  int domain = 0;
  std::string config;
};
// The shipped loopback-only configuration (framework/dds/loopback.xml, or its installed copy); empty if not found.
std::string shipped_loopback_config();
// Checks the domain id and the configuration file; throws ConfigError.
void check_connection(const Connection& c);

struct SimOptions {
  Connection connection;
  Mode mode = Mode::kLockstep;
  double rate = 1.0;            // realtime: simulated seconds per wall second
  double timeout = 5.0;         // lockstep: wait this long for a tick's commands, then brake the robots missing [s]
  int lost_after = 3;           // lockstep: this many timeouts in a row and the robot's node is lost
  double hold = 0.5;            // realtime: a robot whose newest command is older than this brakes [s, simulated]
  double start_timeout = 120.0; // wait this long for every robot's node [s]
  bool quiet = false;
};
// The simulator's side: publishes every robot's state each step and collects the
// commands; a robot whose node is lost brakes to a stop and is flagged, so every
// node perceives it as an obstacle. Its statistics go to metrics.json "transport".
std::unique_ptr<CommandTransport> make_sim_transport(const SimOptions& options);

struct NodeOptions {
  Connection connection;
  double loss = 0.0;            // receive-side loss: each other robot's state sample is dropped with this probability
  double max_age = 0.5;         // a held state older than this is forgotten: that robot is not perceived [s]
  double die_at = -1.0;         // fault injection: SIGKILL itself at this simulated time (before that tick's command)
  double start_timeout = 120.0; // wait this long for the simulator [s]
  double idle_timeout = 30.0;   // the simulator is gone when nothing was heard for this long [s]
  bool quiet = false;
};
// One robot's controller: hears the states, perceives from them, publishes its
// command, until the simulator says the run is done. Returns 0; throws RunError
// when the simulator is not found or goes away.
int run_node(const LoadedScene& scene, const Registry& registry, int robot, const NodeOptions& options);

struct LaunchOptions {
  std::string executable;                 // this gibbsflock binary
  std::vector<std::string> common_args;   // global options for every child (--plugin-path ...)
  std::vector<std::string> scene_args;    // SCENE [--controller P] [--set ...] [--seed N]: the same for every child
  std::vector<std::string> sim_args;      // --mode, --rate, --timeout, --out, --force, --quiet ...
  std::vector<std::string> node_args;     // --loss, --max-age ...
  std::vector<std::string> robots;        // GROUP/INDEX of every robot, in robot order
  std::vector<std::pair<std::string, double>> kills;  // GROUP/INDEX killed at a simulated time
  Connection connection;                  // config empty: the shipped loopback configuration
  bool quiet = false;
};
// Starts the simulator and one node per robot on this machine, waits for the
// simulator and then the nodes; returns the simulator's exit code.
int launch(const LaunchOptions& options);

}  // namespace gibbsflock::dds
