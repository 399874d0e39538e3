// The distributed commands' shared part of the command line (docs/distributed.md): the DDS
// options, the arguments of sim and launch, the scene's groups and the transport's summary.
#pragma once
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gibbsflock/cli/command.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/dds/distributed.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/scene_runtime.hpp"
#include "gibbsflock/transport.hpp"

namespace gibbsflock::dds {

// Options of the distributed mode.
struct DdsArgs {
  std::string transport = "inproc";
  int domain = 0;
  std::string config;
  std::string mode = "lockstep";
  double rate = 1.0, timeout = 5.0, hold = 0.5, start_timeout = 120.0;
  double loss = 0.0, max_age = 0.5;
};

void add_connection_args(CLI::App* cmd, DdsArgs& a);
void add_sim_args(CLI::App* cmd, DdsArgs& a);
void add_node_args(CLI::App* cmd, DdsArgs& a);
// The scene's groups (names, first robot, count) without building anything.
std::vector<GroupRuntime> group_list(const LoadedScene& scene);
// The transport's own statistics (CommandTransport::stats), when it measured any.
void print_transport(const std::optional<TransportStats>& stats);

// sim and launch: the same options (launch adds the nodes' and --kill).
struct SimArgs {
  bool is_launch = false;
  cli::SceneArgs scene;
  DdsArgs dds;
  std::string out;
  std::vector<std::string> kills;  // launch --kill
  bool force = false, quiet = false;
};

// launch --transport dds: the simulator and one node per robot as child processes (cli_launch.cpp).
int run_launch(const LoadedScene& scene, const SimArgs& a, const SimOptions& so, const cli::Context& ctx,
               const std::string& out);
cli::Command sim_command(bool is_launch);  // cli_sim.cpp
cli::Command node_command();               // cli_node.cpp

}  // namespace gibbsflock::dds
