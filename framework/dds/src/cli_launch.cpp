// `gibbsflock launch --transport dds`: the simulator and one node per robot on this machine,
// each a child process of this one (the command itself is sim's, cli_sim.cpp).
#include <filesystem>

#include "cli_args.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/run.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::dds {

namespace {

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

}  // namespace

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

}  // namespace gibbsflock::dds
