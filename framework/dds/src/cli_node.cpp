// `gibbsflock node`: one robot's controller in its own process.
#include <cmath>

#include "cli_args.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/node.hpp"

namespace gibbsflock::dds {

namespace {

struct NodeArgs {
  cli::SceneArgs scene;
  DdsArgs dds;
  std::string robot;
  double die_at = -1.0;
  bool quiet = false;
};

void add_node_options(CLI::App& cmd, NodeArgs& a) {
  cli::add_scene_args(&cmd, a.scene);
  cmd.add_option("--robot", a.robot, "GROUP/INDEX, e.g. purple/0")->required();
  add_node_args(&cmd, a.dds);
  add_connection_args(&cmd, a.dds);
  cmd.add_option("--start-timeout", a.dds.start_timeout, "seconds to wait for the simulator (default 120)");
  cmd.add_option("--die-at", a.die_at, "fault injection: the node kills itself (SIGKILL) at this simulated time [s]");
  cmd.add_flag("--quiet", a.quiet, "no output but errors");
}

int run_node_command(const CLI::App& cmd, const NodeArgs& a, cli::Context& ctx) {
  const LoadedScene scene = load_scene(a.scene.file, cli::scene_options(a.scene), ctx.registry);
  const int robot = parse_robot(a.robot, group_list(scene));
  NodeOptions no;
  no.connection = Connection{a.dds.domain, a.dds.config};
  no.loss = a.dds.loss;
  no.max_age = a.dds.max_age;
  if (cmd.count("--die-at") && !(a.die_at >= 0 && std::isfinite(a.die_at)))
    throw ConfigError(SourceLoc{"--die-at", 0, 0}, "", "expected a simulated time >= 0 [s]");
  no.die_at = a.die_at;
  no.start_timeout = a.dds.start_timeout;
  no.quiet = a.quiet;
  check_connection(no.connection);
  return run_node(scene, ctx.registry, robot, no);
}

}  // namespace

cli::Command node_command() {
  cli::Command c = cli::options_command<NodeArgs>(
      "node",
      "one robot's controller in its own process: hears every robot's state over DDS, perceives from it, "
      "publishes its command",
      cli::kOrderNode, add_node_options, run_node_command);
  c.ends_on_signal = false;  // it polls no flag: the launcher's SIGTERM must end it
  return c;
}


}  // namespace gibbsflock::dds
