// The distributed mode's part of the command line (docs/distributed.md):
// `gibbsflock sim`, `gibbsflock node` and `gibbsflock launch`, registered by
// register_cli_commands (framework/dds/CMakeLists.txt declares it to framework/cli).
#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "gibbsflock/cli/command.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/dds/distributed.hpp"
#include "gibbsflock/node.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/simulator.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::dds {

namespace {

// Options of the distributed mode.
struct DdsArgs {
  std::string transport = "inproc";
  int domain = 0;
  std::string config;
  std::string mode = "lockstep";
  double rate = 1.0, timeout = 5.0, hold = 0.5, start_timeout = 120.0;
  double loss = 0.0, max_age = 0.5;
};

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

// The scene's groups (names, first robot, count) without building anything.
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

// The transport's own statistics (CommandTransport::stats), when it measured any.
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

// ---- sim and launch ----

struct SimArgs {
  bool is_launch = false;
  cli::SceneArgs scene;
  DdsArgs dds;
  std::string out;
  std::vector<std::string> kills;  // launch --kill
  bool force = false, quiet = false;
};

void add_sim_options(CLI::App& cmd, SimArgs& a) {
  cli::add_scene_args(&cmd, a.scene);
  add_sim_args(&cmd, a.dds);
  if (a.is_launch) add_node_args(&cmd, a.dds);
  add_connection_args(&cmd, a.dds);
  if (a.is_launch)
    cmd.add_option("--kill", a.kills, "fault injection: GROUP/INDEX@T kills that robot's node (SIGKILL) at "
                                      "simulated time T [s]; repeatable")->take_all();
  cmd.add_option("--out", a.out, "result folder (default results/<scene>[-<controller>]-seed<N>[-dds-<mode>])");
  cmd.add_flag("--force", a.force, "replace an existing result folder");
  cmd.add_flag("--quiet", a.quiet, "no progress output");
}

// The transport is inproc or dds; DDS options need dds; options of the other mode would be ignored: refuse them.
void check_sim_options(const CLI::App& cmd, const SimArgs& a) {
  const DdsArgs& da = a.dds;
  std::vector<std::string> dds_only = {"--mode", "--rate", "--timeout", "--hold", "--start-timeout", "--domain", "--dds-config"};
  if (a.is_launch) dds_only.insert(dds_only.end(), {"--loss", "--max-age", "--kill"});
  if (da.transport != "inproc" && da.transport != "dds")
    throw ConfigError(SourceLoc{"--transport " + da.transport, 0, 0}, "", "expected inproc or dds");
  if (da.transport == "inproc")
    for (const auto& o : dds_only)
      if (cmd.count(o) > 0) throw ConfigError(SourceLoc{o, 0, 0}, "", "goes with --transport dds");
  if (da.mode == "lockstep")
    for (const char* o : {"--rate", "--hold"})
      if (cmd.count(o)) throw ConfigError(SourceLoc{o, 0, 0}, "", std::string(o) + " is a realtime option; --mode lockstep does not use it");
  if (da.mode == "realtime" && cmd.count("--timeout"))
    throw ConfigError(SourceLoc{"--timeout", 0, 0}, "", "--timeout is a lockstep option; --mode realtime uses --hold");
}

// One run in this process: exactly `run`.
int run_inproc(const LoadedScene& scene, const Registry& registry, const std::string& out, const SimArgs& a) {
  RunOptions opts;
  opts.out_dir = out;
  opts.force = a.force;
  opts.threads = cli::default_threads();
  const auto progress = cli::progress_printer(a.quiet);
  if (progress) opts.observers.push_back(progress.get());
  const RunResult r = run_scene(scene, registry, opts);
  cli::print_summary(r.metrics, r.out_dir);
  return cli::kOk;
}

SimOptions sim_options(const DdsArgs& da, bool quiet) {
  SimOptions so;
  so.connection = Connection{da.domain, da.config};
  so.mode = parse_mode(da.mode);
  so.rate = da.rate;
  so.timeout = da.timeout;
  so.hold = da.hold;
  so.start_timeout = da.start_timeout;
  so.quiet = quiet;
  if (!(da.hold > 0)) throw ConfigError(SourceLoc{"--hold", 0, 0}, "", "must be positive");
  if (!(da.start_timeout > 0)) throw ConfigError(SourceLoc{"--start-timeout", 0, 0}, "", "must be positive");
  check_connection(so.connection);
  return so;
}

// GROUP/INDEX@T with T within the run, each robot once.
std::vector<std::pair<std::string, double>> parse_kills(const std::vector<std::string>& kills, const LoadedScene& scene) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& k : kills) {
    const auto at = k.rfind('@');
    double t = -1;
    try {
      size_t used = 0;
      if (at != std::string::npos) t = std::stod(k.substr(at + 1), &used);
      if (at == std::string::npos || used != k.size() - at - 1 || !(t >= 0)) t = -1;
    } catch (const std::exception&) {
      t = -1;
    }
    if (t < 0) throw ConfigError(SourceLoc{"--kill " + k, 0, 0}, "", "expected GROUP/INDEX@T, e.g. purple/1@20");
    const double duration = scene.params.get_section("time").get_double("duration");
    if (!(t < duration))
      throw ConfigError(SourceLoc{"--kill " + k, 0, 0}, "",
                        "the kill time must lie within the run (time.duration = " + format_double(duration) + " s)");
    const std::string name = k.substr(0, at);
    (void)parse_robot(name, group_list(scene));  // names the groups and their sizes
    for (const auto& [other, when] : out)
      if (other == name) throw ConfigError(SourceLoc{"--kill " + k, 0, 0}, "", "robot " + name + " is killed twice");
    out.emplace_back(name, t);
  }
  return out;
}

// The command lines of launch's children: the simulator's and every node's.
void child_args(LaunchOptions& lo, const SimArgs& a, const std::vector<std::string>& plugin_paths, const std::string& out) {
  const cli::SceneArgs& sa = a.scene;
  const DdsArgs& da = a.dds;
  for (const auto& d : plugin_paths) lo.common_args.insert(lo.common_args.end(), {"--plugin-path", d});
  lo.scene_args.push_back(sa.file);
  if (!sa.controller.empty()) lo.scene_args.insert(lo.scene_args.end(), {"--controller", sa.controller});
  for (const auto& s : sa.sets) lo.scene_args.insert(lo.scene_args.end(), {"--set", s});
  if (sa.seed >= 0) lo.scene_args.insert(lo.scene_args.end(), {"--seed", std::to_string(sa.seed)});
  lo.sim_args = {"--mode", da.mode, "--start-timeout", format_double(da.start_timeout), "--out", out};
  if (da.mode == "lockstep") lo.sim_args.insert(lo.sim_args.end(), {"--timeout", format_double(da.timeout)});
  else lo.sim_args.insert(lo.sim_args.end(), {"--rate", format_double(da.rate), "--hold", format_double(da.hold)});
  if (a.force) lo.sim_args.push_back("--force");
  if (a.quiet) lo.sim_args.push_back("--quiet");
  lo.node_args = {"--loss", format_double(da.loss), "--max-age", format_double(da.max_age), "--start-timeout",
                  format_double(da.start_timeout)};
}

int run_launch(const LoadedScene& scene, const SimArgs& a, const SimOptions& so, const cli::Context& ctx,
               const std::string& out) {
  const DdsArgs& da = a.dds;
  if (!(da.loss >= 0.0 && da.loss < 1.0)) throw ConfigError(SourceLoc{"--loss", 0, 0}, "", "the loss must be in [0, 1)");
  if (!(da.max_age > 0.0)) throw ConfigError(SourceLoc{"--max-age", 0, 0}, "", "must be positive");
  (void)make_sim_transport(so);  // checks the options before anything starts
  LaunchOptions lo;
  lo.executable = fs::read_symlink("/proc/self/exe").string();
  child_args(lo, a, ctx.plugin_paths, out);
  for (const auto& g : scene.params.get_records("groups"))
    for (int64_t k = 0; k < g.get_int("count"); ++k) lo.robots.push_back(g.get_string("name") + "/" + std::to_string(k));
  lo.kills = parse_kills(a.kills, scene);
  lo.connection = so.connection;
  lo.quiet = a.quiet;
  prepare_output_dir(out, a.force);
  return launch(lo);
}

int run_sim_dds(const LoadedScene& scene, const Registry& registry, const SimOptions& so, const SimArgs& a,
                const std::string& out) {
  auto transport = make_sim_transport(so);
  RunOptions opts;
  opts.out_dir = out;
  opts.force = a.force;
  opts.threads = 1;
  opts.transport = transport.get();
  const auto progress = cli::progress_printer(a.quiet);
  if (progress) opts.observers.push_back(progress.get());
  const RunResult r = run_scene(scene, registry, opts);
  cli::print_summary(r.metrics, r.out_dir);
  print_transport(r.metrics.transport);
  return cli::kOk;
}

int run_sim(const CLI::App& cmd, const SimArgs& a, cli::Context& ctx) {
  check_sim_options(cmd, a);
  const DdsArgs& da = a.dds;
  if (a.is_launch && da.transport != "dds" && !a.quiet)
    std::cerr << "launch: --transport inproc (the default): one process, exactly like `run`; "
                 "--transport dds starts one process per robot\n";
  const LoadedScene scene = load_scene(a.scene.file, cli::scene_options(a.scene), ctx.registry);
  const bool dds = da.transport == "dds";
  const std::string out = a.out.empty() ? cli::default_out(a.scene, scene, dds ? "-dds-" + da.mode : "") : a.out;
  if (!dds) return run_inproc(scene, ctx.registry, out, a);
  const SimOptions so = sim_options(da, a.quiet);
  return a.is_launch ? run_launch(scene, a, so, ctx, out) : run_sim_dds(scene, ctx.registry, so, a, out);
}

cli::Command sim_command(bool is_launch) {
  const std::string help =
      is_launch ? "the simulator and one node per robot on this machine (--transport dds); writes the same result folder as run"
                : "the physics, clock and recorder of a distributed run; the commands come from one node per robot "
                  "(--transport dds)";
  cli::Command c = cli::options_command<SimArgs>(is_launch ? "launch" : "sim", help,
                                                is_launch ? cli::kOrderLaunch : cli::kOrderSim,
                                                [is_launch](CLI::App& cmd, SimArgs& a) {
                                                  a.is_launch = is_launch;
                                                  add_sim_options(cmd, a);
                                                },
                                                run_sim);
  c.ends_on_signal = !is_launch;  // launch forwards SIGINT/SIGTERM to its children itself
  return c;
}

// ---- node ----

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

cli::Command node_command() {
  cli::Command c = cli::options_command<NodeArgs>(
      "node",
      "one robot's controller in its own process: hears every robot's state over DDS, perceives from it, "
      "publishes its command",
      cli::kOrderNode, add_node_options, run_node_command);
  c.ends_on_signal = false;  // it polls no flag: the launcher's SIGTERM must end it
  return c;
}

}  // namespace

void register_cli_commands(cli::CommandList& list) {
  list.add(sim_command(false));
  list.add(node_command());
  list.add(sim_command(true));
}

}  // namespace gibbsflock::dds
