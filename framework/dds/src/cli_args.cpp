// The distributed commands' shared options, and their registration: `gibbsflock sim`, `node` and
// `launch` (framework/dds/CMakeLists.txt declares register_cli_commands to framework/cli).
#include "cli_args.hpp"

#include <iostream>

namespace gibbsflock::dds {

void add_connection_args(CLI::App* cmd, DdsArgs& a) {
  cmd->add_option("--domain", a.domain, "DDS domain id, 0-232 (default 0; give each concurrent run its own)");
  cmd->add_option("--dds-config", a.config, "Cyclone DDS configuration file (sets CYCLONEDDS_URI; launch: default the "
                                            "shipped loopback-only framework/dds/loopback.xml)");
}

void add_sim_args(CLI::App* cmd, DdsArgs& a) {
  cmd->add_option("--transport", a.transport, "inproc (the default: every controller in this process, as run) or dds");
  cmd->add_option("--mode", a.mode, "dds: lockstep (the default: every tick waits for every command, identical to run) "
                                    "or realtime (wall-clock rate, best-effort)");
  cmd->add_option("--rate", a.rate, "realtime: simulated seconds per wall second (default 1)");
  cmd->add_option("--timeout", a.timeout, "lockstep: seconds to wait for a tick's commands before the robots missing brake (default 5)");
  cmd->add_option("--hold", a.hold, "realtime: a robot whose newest command is older than this brakes [s] (default 0.5)");
  cmd->add_option("--start-timeout", a.start_timeout, "seconds to wait for every robot's node (default 120)");
}

void add_node_args(CLI::App* cmd, DdsArgs& a) {
  cmd->add_option("--loss", a.loss, "receive-side message loss: each other robot's state is dropped with this probability, "
                                    "in [0, 1); before the scene's sensing model, which perceives what the node kept");
  cmd->add_option("--max-age", a.max_age, "a held state older than this is forgotten, its robot not perceived [s] (default 0.5)");
}

std::vector<GroupRuntime> group_list(const LoadedScene& scene) {
  std::vector<GroupRuntime> out;
  int first = 0;
  for (const auto& g : scene.params.get_records("groups")) {
    GroupRuntime r;
    r.name = g.get_string("name");
    r.first = first;
    r.count = static_cast<int>(g.get_int("count"));
    first += r.count;
    out.push_back(std::move(r));
  }
  return out;
}

void print_transport(const std::optional<TransportStats>& stats) {
  if (!stats || !stats->link) return;
  const LinkStats& t = *stats->link;
  using cli::fixed;
  std::cout << "transport: " << stats->name << " " << t.mode << ", " << fixed(t.wall_seconds, 2)
            << " s wall, states published " << fixed(t.state_publish_rate_hz, 0) << "/s, commands received "
            << fixed(t.command_rate_hz, 0) << "/s, each node heard " << fixed(t.node_state_rate_hz, 0) << " states/s\n";
  std::cout << "state age: mean " << fixed(t.state_age_ticks.mean, 3) << " ticks (" << fixed(t.state_age_ms.mean, 2)
            << " ms), max " << fixed(t.state_age_ticks.max, 0) << " ticks (" << fixed(t.state_age_ms.max, 2)
            << " ms)   braked robot-steps " << t.braked_robot_steps << "   lost nodes " << t.lost_nodes
            << "   states lost " << t.states_lost << "\n";
}

void register_cli_commands(cli::CommandList& list) {
  list.add(sim_command(false));
  list.add(node_command());
  list.add(sim_command(true));
}

}  // namespace gibbsflock::dds
