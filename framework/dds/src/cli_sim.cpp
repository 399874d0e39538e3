// `gibbsflock sim` (the physics, clock and recorder of a distributed run) and the command that
// `launch` shares with it; launch's own part is cli_launch.cpp.
#include <iostream>

#include "cli_args.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/run.hpp"

namespace gibbsflock::dds {

namespace {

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

}  // namespace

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

}  // namespace gibbsflock::dds
