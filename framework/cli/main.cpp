// The gibbsflock command line.
//
// Exit codes: 0 done; 2 invalid input (scene, preset, option); 3 a plugin
// library could not be loaded; 4 a fault during the run (the result folder is
// marked failed); 5 the output folder cannot be used.
#include <limits>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <fstream>
#include <sstream>
#include <thread>

#include "gibbsflock/batch.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/scene.hpp"
#include "gibbsflock/node.hpp"
#include "gibbsflock/simulator.hpp"
#include "gibbsflock/tuning/tune.hpp"
#ifdef GIBBSFLOCK_HAVE_DDS
#include "gibbsflock/dds/distributed.hpp"
#endif

namespace fs = std::filesystem;
using namespace gibbsflock;

namespace {

enum Exit { kOk = 0, kBadInput = 2, kPluginLoad = 3, kRunFault = 4, kOutput = 5, kFigures = 6 };

struct Common {
  std::vector<std::string> plugin_paths;
};

struct SceneArgs {
  std::string file;
  std::string controller;
  std::vector<std::string> sets;
  int64_t seed = -1;
};

void add_scene_args(CLI::App* cmd, SceneArgs& a, bool required = true) {
  auto* opt = cmd->add_option("scene", a.file, "scene YAML file");
  if (required) opt->required();
  cmd->add_option("--controller", a.controller, "controller preset for every group (e.g. grf_heuristic)");
  cmd->add_option("--set", a.sets, "override PATH=VALUE (e.g. groups.*.controller.sampler.k_u=0.3); repeatable")
      ->take_all();
  // Read as text: CLI11 would clamp a number above int64's range instead of refusing it.
  cmd->add_option_function<std::string>(
         "--seed",
         [&a](const std::string& text) {
           std::vector<uint64_t> one;
           try {
             one = parse_seeds(text);
           } catch (const ConfigError& e) {
             throw CLI::ValidationError("--seed", e.bare_message());
           }
           if (one.size() != 1 || text.find_first_not_of("0123456789") != std::string::npos)
             throw CLI::ValidationError("--seed", "expected one seed, a whole number from 0 to " +
                                                      std::to_string(std::numeric_limits<int64_t>::max()));
           a.seed = static_cast<int64_t>(one[0]);
         },
         "seed (overrides the scene's)")
      ->type_name("SEED");
}

SceneOptions scene_options(const SceneArgs& a) {
  SceneOptions o;
  o.controller = a.controller;
  for (const auto& s : a.sets) o.overrides.push_back(parse_override(s));
  if (a.seed >= 0) o.seed = static_cast<uint64_t>(a.seed);
  return o;
}

Registry make_registry(const Common& c) {
  for (const auto& d : c.plugin_paths)
    if (!fs::is_directory(d)) throw ConfigError(SourceLoc{"--plugin-path " + d, 0, 0}, "", "no such folder");
  Registry r;
  r.load_directories(Registry::default_search_path(c.plugin_paths));
  return r;
}

int default_threads() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::string fmt(const nlohmann::json& v, int prec = 4) {
  if (v.is_null()) return "-";
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v.get<double>());
  return buf;
}

void print_summary(const std::string& metrics, const std::string& out) {
  const auto j = nlohmann::json::parse(metrics);
  std::cout << "result: " << out << "\n";
  std::cout << "success: " << fmt(j["success"]) << "   collision events: inter-robot "
            << fmt(j["collisions"]["inter_robot"]["events"]) << ", static " << fmt(j["collisions"]["static"]["events"])
            << ", dynamic " << fmt(j["collisions"]["dynamic"]["events"]) << ", arena "
            << fmt(j["collisions"]["arena"]["events"]) << "\n";
  const auto& o = j["overall"];
  std::cout << "r_dev " << fmt(o["r_dev"]) << " m   u_avg " << fmt(o["u_avg"]) << " m/s^2   L_avg " << fmt(o["L_avg"], 2)
            << " m   r_static_min " << fmt(o["r_static_min"]) << " m   r_dynamic_min " << fmt(o["r_dynamic_min"])
            << " m   r_inter_min " << fmt(o["r_inter_min"]) << " m\n";
  std::cout << "t_cal_avg " << fmt(j["timing"]["t_cal_avg"], 6) << " s/step   real-time factor "
            << fmt(j["timing"]["real_time_factor"], 1) << "   candidates/robot-step "
            << fmt(j["controller_stats"]["candidates_per_robot_step"], 1) << "   iterations/robot-step "
            << fmt(j["controller_stats"]["iterations_per_robot_step"], 2) << "\n";
}

std::function<void(int64_t, int64_t)> progress_printer(bool quiet) {
  if (quiet) return {};
  const bool tty = isatty(STDERR_FILENO);
  auto last = std::make_shared<int>(-1);
  return [tty, last](int64_t k, int64_t n) {
    const int pct = static_cast<int>(100 * k / std::max<int64_t>(1, n));
    if (tty) {
      if (pct == *last && k != n) return;
      *last = pct;
      const int width = 40, fill = pct * width / 100;
      std::cerr << "\r[" << std::string(static_cast<size_t>(fill), '#') << std::string(static_cast<size_t>(width - fill), ' ')
                << "] " << pct << "% step " << k << "/" << n << (k == n ? "\n" : "") << std::flush;
    } else if (pct / 10 != *last / 10 || k == n) {
      *last = pct;
      std::cerr << "progress: " << pct << "% (step " << k << "/" << n << ")\n";
    }
  };
}

// The figure script: beside the sources, or in the installed share folder.
std::string figure_script() {
  for (const std::string& p : {std::string(GIBBSFLOCK_SOURCE_DIR) + "/scripts/figures.py",
                               std::string(GIBBSFLOCK_SHARE_DIR) + "/scripts/figures.py"})
    if (fs::exists(p)) return p;
  return "";
}

int make_figures(const std::string& dir) {
  const std::string script = figure_script();
  if (script.empty()) {
    std::cerr << "error: scripts/figures.py not found; no figures written (use --no-figures to skip)\n";
    return kFigures;
  }
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + dir + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "error: the figure script failed (" << cmd << "); the metrics are complete, the figures are not\n";
    return kFigures;
  }
  std::cout << "figures: " << dir << "/fig_*.png\n";
  return kOk;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) out.push_back(part);
  return out;
}

std::function<void(size_t, size_t)> batch_progress(bool quiet) {
  if (quiet) return {};
  return [](size_t d, size_t n) { std::cerr << "runs: " << d << "/" << n << " done\n"; };
}

int report(const std::exception& e, int code) {
  std::cerr << "error: " << e.what() << "\n";
  return code;
}

int describe_plugins(const Registry& reg, const std::string& only) {
  bool found = false;
  for (const PluginInfo* p : reg.all()) {
    if (!only.empty() && p->type != only) continue;
    found = true;
    std::cout << p->kind << " " << p->type << " - " << p->summary << "\n    library: " << p->library_path << "\n";
    std::function<void(const std::vector<ParamSpec>&, int)> dump = [&](const std::vector<ParamSpec>& specs, int depth) {
      for (const auto& s : specs) {
        std::cout << std::string(static_cast<size_t>(4 + 2 * depth), ' ') << s.name << " (" << to_string(s.type);
        if (!s.unit.empty()) std::cout << ", " << s.unit;
        if (!s.plugin_kind.empty()) std::cout << ", kind " << s.plugin_kind;
        std::cout << ") default " << s.default_str();
        const std::string b = s.bounds_str();
        if (!b.empty()) std::cout << " " << b;
        std::cout << ": " << s.doc << "\n";
        if (!s.fields.empty()) dump(s.fields, depth + 1);
      }
    };
    if (p->parameters.empty()) std::cout << "    (no parameters)\n";
    dump(p->parameters, 0);
  }
  if (!found) {
    std::cerr << "error: no plugin of type '" << only << "'\n";
    return kBadInput;
  }
  return kOk;
}

// Options of the distributed mode (docs/distributed.md).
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
  cmd->add_option("--loss", a.loss, "receive-side message loss: each other robot's state is dropped with this probability, in [0, 1)");
  cmd->add_option("--max-age", a.max_age, "a held state older than this is forgotten, its robot not perceived [s] (default 0.5)");
}

// The transport is inproc or dds; DDS options need dds; dds needs the DDS build; the DDS path has exact sensing only.
void check_transport(CLI::App* cmd, const DdsArgs& a, const std::vector<std::string>& dds_only) {
  if (a.transport != "inproc" && a.transport != "dds")
    throw ConfigError(SourceLoc{"--transport " + a.transport, 0, 0}, "", "expected inproc or dds");
  if (a.transport == "inproc")
    for (const auto& o : dds_only)
      if (cmd->count(o) > 0) throw ConfigError(SourceLoc{o, 0, 0}, "", "goes with --transport dds");
#ifndef GIBBSFLOCK_HAVE_DDS
  if (a.transport == "dds")
    throw ConfigError(SourceLoc{"--transport dds", 0, 0}, "",
                      "this gibbsflock was built without the distributed mode (Cyclone DDS not found): install "
                      "cyclonedds-dev and cyclonedds-tools and configure with -DGIBBSFLOCK_DDS=ON");
#endif
}

void require_dds_build(const std::string& command) {
#ifndef GIBBSFLOCK_HAVE_DDS
  throw ConfigError(SourceLoc{command, 0, 0}, "",
                    "this gibbsflock was built without the distributed mode (Cyclone DDS not found): install "
                    "cyclonedds-dev and cyclonedds-tools and configure with -DGIBBSFLOCK_DDS=ON");
#else
  (void)command;
#endif
}

[[maybe_unused]] void require_exact_sensing(const LoadedScene& scene) {
  const Params& s = scene.params.get_section("sensing");
  if (!SensingOptions::from(s, scene.params.get_section("time").get_double("dt")).exact())
    throw ConfigError(s.loc, "sensing",
                      "the distributed mode supports exact sensing only: this scene's sensing: section (noise, delay or "
                      "packet loss) would be ignored; remove it, or use --loss for receive-side message loss");
}

// The scene's groups (names, first robot, count) without building anything.
[[maybe_unused]] std::vector<GroupRuntime> group_list(const LoadedScene& scene) {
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

std::string default_out(const SceneArgs& a, const LoadedScene& scene, const std::string& suffix) {
  return "results/" + scene.params.get_string("name") + (a.controller.empty() ? "" : "-" + a.controller) + "-seed" +
         std::to_string(scene.params.get_int("seed")) + suffix;
}

[[maybe_unused]] void print_transport(const std::string& metrics) {
  const auto j = nlohmann::json::parse(metrics);
  if (!j.contains("transport")) return;
  const auto& t = j["transport"];
  std::cout << "transport: " << t.value("name", std::string("?")) << " " << t.value("mode", std::string("")) << ", "
            << fmt(t["wall_seconds"], 2) << " s wall, states published " << fmt(t["state_publish_rate_hz"], 0)
            << "/s, commands received " << fmt(t["command_rate_hz"], 0) << "/s, each node heard "
            << fmt(t["node_state_rate_hz"], 0) << " states/s\n";
  std::cout << "state age: mean " << fmt(t["state_age_ticks"]["mean"], 3) << " ticks (" << fmt(t["state_age_ms"]["mean"], 2)
            << " ms), max " << fmt(t["state_age_ticks"]["max"], 0) << " ticks (" << fmt(t["state_age_ms"]["max"], 2)
            << " ms)   braked robot-steps " << fmt(t["braked_robot_steps"]) << "   lost nodes " << fmt(t["lost_nodes"])
            << "   states lost " << fmt(t["states_lost"]) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gibbsflock: multi-robot flocking in congested places (GRF predictive control and baselines)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("gibbsflock ") + GIBBSFLOCK_VERSION);
  Common common;
  app.add_option("--plugin-path", common.plugin_paths, "extra plugin folder, searched first; repeatable");
  app.footer(
      "Exit codes: 0 done, 2 invalid input, 3 plugin library not loadable, 4 fault during the run, 5 output folder "
      "unusable, 6 figures could not be made (the metrics are complete).");

  SceneArgs run_args;
  std::string out_dir;
  bool force = false, quiet = false;
  int threads = default_threads();
  CLI::App* run = app.add_subcommand("run", "run a scene and write metrics.json, trajectory.csv and config.yaml");
  add_scene_args(run, run_args, false);  // optional with --sweep scene=...
  run->add_option("--out", out_dir, "result folder (default results/<scene>[-<controller>]-seed<N>)");
  run->add_flag("--force", force, "replace an existing result folder");
  run->add_option("--threads", threads, "threads across robots (default: all cores)")->check(CLI::PositiveNumber);
  run->add_flag("--quiet", quiet, "no progress output");

  std::string sweep;
  std::string run_seeds;
  bool run_figures = false;
  run->add_option("--sweep", sweep, "PATH=V1,V2,...: one run per value (and per seed of --seeds); writes sweep.json/.md");
  std::string sweep_labels, sweep_label_name;
  run->add_option("--sweep-labels", sweep_labels, "with --sweep: labels of the values for tables and plots (e.g. 2,4,6,8)");
  run->add_option("--sweep-name", sweep_label_name, "with --sweep: name of the swept quantity (e.g. robots_per_group)");
  run->add_option("--seeds", run_seeds, "with --sweep: seeds, e.g. 1-5 (default: the scene's)");
  run->add_flag("--figures", run_figures, "write the figures (scripts/figures.py) into the result folder");

  SceneArgs cmp_args;
  std::string cmp_controllers, cmp_seeds = "1", cmp_out;
  bool cmp_force = false, cmp_quiet = false, cmp_no_figures = false;
  int cmp_parallel = default_threads();
  CLI::App* compare = app.add_subcommand("compare", "run several controllers on the same scene and seeds, side by side");
  add_scene_args(compare, cmp_args);
  std::string cmp_tuned;
  compare->add_option("--controllers", cmp_controllers, "comma-separated presets, e.g. grf_heuristic,olfati_saber");
  compare->add_option("--tuned", cmp_tuned, "comma-separated `gibbsflock tune` folders: adds each tuned preset "
                                            "(e.g. grf_heuristic_tuned; two tunes of one controller are told apart "
                                            "by their folder's name) beside its default");
  compare->add_option("--seeds", cmp_seeds, "seeds, e.g. 1-10 or 1,3,5 (default 1)");
  compare->add_option("--out", cmp_out, "comparison folder (default results/compare-<scene>)");
  compare->add_option("--threads", cmp_parallel, "runs in parallel (each run single-threaded)")->check(CLI::PositiveNumber);
  compare->add_flag("--force", cmp_force, "replace existing result folders");
  compare->add_flag("--quiet", cmp_quiet, "no progress output");
  compare->add_flag("--no-figures", cmp_no_figures, "skip the figures");

  SceneArgs plan_args;
  std::string plan_group, plan_out;
  bool plan_force = false, plan_figures = true;
  CLI::App* plan = app.add_subcommand("plan", "build each group's reference (e.g. OMPL through the openings) and write it");
  add_scene_args(plan, plan_args);
  plan->add_option("--group", plan_group, "only this group");
  plan->add_option("--out", plan_out, "folder (default results/plan-<scene>)");
  plan->add_flag("--force", plan_force, "replace an existing folder");
  plan->add_flag("!--no-figures", plan_figures, "skip the figure");

  tuning::TuneOptions tune_opts;
  tune_opts.threads = default_threads();
  CLI::App* tune = app.add_subcommand("tune", "tune a controller's gains on a scene (NLopt or Ceres); docs/tuning.md");
  tune->add_option("scene", tune_opts.scene, "scene YAML file")->required();
  tune->add_option("--controller", tune_opts.controller, "controller preset (default: the space's `preset:`)");
  tune->add_option("--set", tune_opts.sets, "override PATH=VALUE before tuning; repeatable")->take_all();
  tune->add_option("--space", tune_opts.space, "search space YAML (or a shipped one: grf_heuristic, olfati_saber, vasarhelyi)")
      ->required();
  tune->add_option("--objective", tune_opts.objective, "objective YAML (default: tuning/objectives/default.yaml)");
  tune->add_option("--backend", tune_opts.backend, "nlopt (GN_CRS2_LM then LN_SBPLX), nlopt:ALGO, nlopt:ALGO+LOCAL or ceres");
  tune->add_option("--budget", tune_opts.budget, "evaluations (each = one run per training seed), default 200")
      ->check(CLI::PositiveNumber);
  tune->add_option("--seeds", tune_opts.seeds, "training seeds, the same for every evaluation (default 1-4)");
  tune->add_option("--holdout", tune_opts.holdout, "held-out seeds for the final report (default 11-20; none to skip)");
  tune->add_option("--threads", tune_opts.threads, "runs in parallel (default: all cores)")->check(CLI::PositiveNumber);
  tune->add_option("--out", tune_opts.out, "tuning folder: tuning.json, report.md, controllers/, fig_convergence.png")->required();
  tune->add_flag("--force", tune_opts.force, "start over in an existing tuning folder");
  tune->add_flag("--resume", tune_opts.resume, "continue from DIR/tuning.json (recorded evaluations are re-used)");
  tune->add_option("--tuner-seed", tune_opts.tuner_seed, "seed of the optimiser's random numbers (nlopt_srand), default 1");
  tune->add_option("--polish-fraction", tune_opts.polish_fraction, "two-stage NLopt: budget share of the local stage (0.25)");
  tune->add_option("--initial-step", tune_opts.initial_step, "local NLopt: initial step in the unit cube (0.1)");
  tune->add_option("--ceres-step", tune_opts.ceres_step, "Ceres central differences: step as a fraction of each range (1e-2)");
  tune->add_option("--population", tune_opts.population, "NLopt population (0: the algorithm's default)")
      ->check(CLI::NonNegativeNumber);
  tune->add_flag("--quiet", tune_opts.quiet, "no progress line");
  tune->add_flag("!--no-figures", tune_opts.figures, "skip fig_convergence.png");

  std::string describe;
  CLI::App* plugins = app.add_subcommand("plugins", "list the plugins found, with their parameters");
  plugins->add_option("--describe", describe, "show one plugin type only");

  // The distributed mode (docs/distributed.md).
  SceneArgs sim_scene;
  DdsArgs sim_dds;
  std::string sim_out;
  bool sim_force = false, sim_quiet = false;
  CLI::App* sim_cmd = app.add_subcommand("sim", "the physics, clock and recorder of a distributed run; the commands come "
                                                "from one node per robot (--transport dds)");
  add_scene_args(sim_cmd, sim_scene);
  add_sim_args(sim_cmd, sim_dds);
  add_connection_args(sim_cmd, sim_dds);
  sim_cmd->add_option("--out", sim_out, "result folder (default results/<scene>[-<controller>]-seed<N>[-dds-<mode>])");
  sim_cmd->add_flag("--force", sim_force, "replace an existing result folder");
  sim_cmd->add_flag("--quiet", sim_quiet, "no progress output");

  SceneArgs node_scene;
  DdsArgs node_dds;
  std::string node_robot;
  double node_die_at = -1.0;
  bool node_quiet = false;
  CLI::App* node_cmd = app.add_subcommand("node", "one robot's controller in its own process: hears every robot's state "
                                                  "over DDS, perceives from it, publishes its command");
  add_scene_args(node_cmd, node_scene);
  node_cmd->add_option("--robot", node_robot, "GROUP/INDEX, e.g. purple/0")->required();
  add_node_args(node_cmd, node_dds);
  add_connection_args(node_cmd, node_dds);
  node_cmd->add_option("--start-timeout", node_dds.start_timeout, "seconds to wait for the simulator (default 120)");
  node_cmd->add_option("--die-at", node_die_at, "fault injection: the node kills itself (SIGKILL) at this simulated time [s]");
  node_cmd->add_flag("--quiet", node_quiet, "no output but errors");

  SceneArgs launch_scene;
  DdsArgs launch_dds;
  std::string launch_out;
  std::vector<std::string> launch_kills;
  bool launch_force = false, launch_quiet = false;
  CLI::App* launch_cmd = app.add_subcommand("launch", "the simulator and one node per robot on this machine (--transport "
                                                      "dds); writes the same result folder as run");
  add_scene_args(launch_cmd, launch_scene);
  add_sim_args(launch_cmd, launch_dds);
  add_node_args(launch_cmd, launch_dds);
  add_connection_args(launch_cmd, launch_dds);
  launch_cmd->add_option("--kill", launch_kills, "fault injection: GROUP/INDEX@T kills that robot's node (SIGKILL) at "
                                                 "simulated time T [s]; repeatable")->take_all();
  launch_cmd->add_option("--out", launch_out, "result folder (default results/<scene>[-<controller>]-seed<N>[-dds-<mode>])");
  launch_cmd->add_flag("--force", launch_force, "replace an existing result folder");
  launch_cmd->add_flag("--quiet", launch_quiet, "no progress output");

  SceneArgs val_args;
  CLI::App* validate = app.add_subcommand("validate", "check a scene (or a controller preset) without running it");
  add_scene_args(validate, val_args);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInput;
  }

  Registry registry;
  try {
    registry = make_registry(common);
  } catch (const PluginLoadError& e) {
    return report(e, kPluginLoad);
  } catch (const ConfigError& e) {
    return report(e, kBadInput);
  }

  try {
    for (const auto& [lib, why] : registry.load_failures()) std::cerr << "warning: " << why << "\n";
    if (*plugins) return describe_plugins(registry, describe);

    if (*validate) {
      const ConfigNode top = load_yaml_file(val_args.file);
      if (top.is_map() && top.get("type") && !top.get("groups")) {
        if (!val_args.controller.empty() || !val_args.sets.empty() || val_args.seed >= 0)
          throw ConfigError(SourceLoc{val_args.file, 0, 0}, "", "--controller, --set and --seed apply to scenes, not to a preset");
        validate_plugin(top, "controller", registry, "");
        std::cout << "OK " << val_args.file << " (controller preset)\n";
        return kOk;
      }
      const LoadedScene scene = load_scene(val_args.file, scene_options(val_args), registry);
      Simulation sim(scene, registry, 1);  // builds obstacles, references, controllers and checks the start
      std::cout << "OK " << val_args.file << " (" << sim.robot_count() << " robots, " << sim.groups().size()
                << " groups, " << sim.world().shapes().size() << " static shapes, " << sim.total_steps() << " steps)\n";
      return kOk;
    }

    if (*sim_cmd || *launch_cmd) {
      const bool is_launch = launch_cmd->parsed();
      CLI::App* cmd = is_launch ? launch_cmd : sim_cmd;
      const SceneArgs& sa = is_launch ? launch_scene : sim_scene;
      const DdsArgs& da = is_launch ? launch_dds : sim_dds;
      std::vector<std::string> dds_only = {"--mode", "--rate", "--timeout", "--hold", "--start-timeout", "--domain", "--dds-config"};
      if (is_launch) dds_only.insert(dds_only.end(), {"--loss", "--max-age", "--kill"});
      check_transport(cmd, da, dds_only);
      // Options of the other mode would be ignored: refuse them.
      if (da.mode == "lockstep")
        for (const char* o : {"--rate", "--hold"})
          if (cmd->count(o)) throw ConfigError(SourceLoc{o, 0, 0}, "", std::string(o) + " is a realtime option; --mode lockstep does not use it");
      if (da.mode == "realtime" && cmd->count("--timeout"))
        throw ConfigError(SourceLoc{"--timeout", 0, 0}, "", "--timeout is a lockstep option; --mode realtime uses --hold");
      if (is_launch && da.transport != "dds" && !launch_quiet)
        std::cerr << "launch: --transport inproc (the default): one process, exactly like `run`; "
                     "--transport dds starts one process per robot\n";
      const LoadedScene scene = load_scene(sa.file, scene_options(sa), registry);
      const bool dds = da.transport == "dds";
      std::string out = is_launch ? launch_out : sim_out;
      if (out.empty()) out = default_out(sa, scene, dds ? "-dds-" + da.mode : "");
      const bool force = is_launch ? launch_force : sim_force;
      const bool quiet = is_launch ? launch_quiet : sim_quiet;
      if (!dds) {  // in-process: exactly `run`
        RunOptions opts;
        opts.out_dir = out;
        opts.force = force;
        opts.threads = threads;
        opts.progress = progress_printer(quiet);
        const RunResult r = run_scene(scene, registry, opts);
        print_summary(r.metrics_json, r.out_dir);
        return kOk;
      }
#ifdef GIBBSFLOCK_HAVE_DDS
      require_exact_sensing(scene);
      dds::SimOptions so;
      so.connection = dds::Connection{da.domain, da.config};
      so.mode = dds::parse_mode(da.mode);
      so.rate = da.rate;
      so.timeout = da.timeout;
      so.hold = da.hold;
      so.start_timeout = da.start_timeout;
      so.quiet = quiet;
      if (!(da.hold > 0)) throw ConfigError(SourceLoc{"--hold", 0, 0}, "", "must be positive");
      if (!(da.start_timeout > 0)) throw ConfigError(SourceLoc{"--start-timeout", 0, 0}, "", "must be positive");
      dds::check_connection(so.connection);
      if (is_launch) {
        if (!(da.loss >= 0.0 && da.loss < 1.0)) throw ConfigError(SourceLoc{"--loss", 0, 0}, "", "the loss must be in [0, 1)");
        if (!(da.max_age > 0.0)) throw ConfigError(SourceLoc{"--max-age", 0, 0}, "", "must be positive");
        (void)dds::make_sim_transport(so);  // checks the options before anything starts
        dds::LaunchOptions lo;
        lo.executable = fs::read_symlink("/proc/self/exe").string();
        for (const auto& d : common.plugin_paths) lo.common_args.insert(lo.common_args.end(), {"--plugin-path", d});
        lo.scene_args.push_back(sa.file);
        if (!sa.controller.empty()) lo.scene_args.insert(lo.scene_args.end(), {"--controller", sa.controller});
        for (const auto& s : sa.sets) lo.scene_args.insert(lo.scene_args.end(), {"--set", s});
        if (sa.seed >= 0) lo.scene_args.insert(lo.scene_args.end(), {"--seed", std::to_string(sa.seed)});
        lo.sim_args = {"--mode", da.mode, "--start-timeout", format_double(da.start_timeout), "--out", out};
        if (da.mode == "lockstep") lo.sim_args.insert(lo.sim_args.end(), {"--timeout", format_double(da.timeout)});
        else lo.sim_args.insert(lo.sim_args.end(), {"--rate", format_double(da.rate), "--hold", format_double(da.hold)});
        if (force) lo.sim_args.push_back("--force");
        if (quiet) lo.sim_args.push_back("--quiet");
        lo.node_args = {"--loss", format_double(da.loss), "--max-age", format_double(da.max_age), "--start-timeout",
                        format_double(da.start_timeout)};
        for (const auto& g : scene.params.get_records("groups"))
          for (int64_t k = 0; k < g.get_int("count"); ++k) lo.robots.push_back(g.get_string("name") + "/" + std::to_string(k));
        for (const auto& k : launch_kills) {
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
          for (const auto& [other, when] : lo.kills)
            if (other == name) throw ConfigError(SourceLoc{"--kill " + k, 0, 0}, "", "robot " + name + " is killed twice");
          lo.kills.emplace_back(name, t);
        }
        lo.connection = so.connection;
        lo.quiet = quiet;
        prepare_output_dir(out, force);
        return dds::launch(lo);
      }
      auto transport = dds::make_sim_transport(so);
      RunOptions opts;
      opts.out_dir = out;
      opts.force = force;
      opts.threads = 1;
      opts.transport = transport.get();
      opts.progress = progress_printer(quiet);
      const RunResult r = run_scene(scene, registry, opts);
      print_summary(r.metrics_json, r.out_dir);
      print_transport(r.metrics_json);
      return kOk;
#endif
    }

    if (*node_cmd) {
      require_dds_build("node");
      const LoadedScene scene = load_scene(node_scene.file, scene_options(node_scene), registry);
#ifdef GIBBSFLOCK_HAVE_DDS
      require_exact_sensing(scene);
      const int robot = parse_robot(node_robot, group_list(scene));
      dds::NodeOptions no;
      no.connection = dds::Connection{node_dds.domain, node_dds.config};
      no.loss = node_dds.loss;
      no.max_age = node_dds.max_age;
      if (node_cmd->count("--die-at") && !(node_die_at >= 0 && std::isfinite(node_die_at)))
        throw ConfigError(SourceLoc{"--die-at", 0, 0}, "", "expected a simulated time >= 0 [s]");
      no.die_at = node_die_at;
      no.start_timeout = node_dds.start_timeout;
      no.quiet = node_quiet;
      dds::check_connection(no.connection);
      return dds::run_node(scene, registry, robot, no);
#endif
    }

    if (*tune) {
      // Options of the other backend would be ignored (and yet block a resume): refuse them.
      const bool ceres = tune_opts.backend == "ceres";
      const char* nlopt_only[] = {"--tuner-seed", "--polish-fraction", "--initial-step", "--population"};
      for (const char* o : nlopt_only)
        if (ceres && tune->count(o))
          throw ConfigError(SourceLoc{o, 0, 0}, "", std::string(o) + " is an NLopt option; --backend ceres does not use it");
      if (!ceres && tune->count("--ceres-step"))
        throw ConfigError(SourceLoc{"--ceres-step", 0, 0}, "", "--ceres-step is a Ceres option; use it with --backend ceres");
      if (tune->count("--polish-fraction") && tune_opts.backend != "nlopt" && !tune_opts.backend.empty())
        throw ConfigError(SourceLoc{"--polish-fraction", 0, 0}, "",
                          "--polish-fraction splits the default two-stage NLopt backend; --backend " + tune_opts.backend +
                              " names its own stages");
      for (int a = 0; a < argc; ++a) tune_opts.command_line += (a ? " " : "") + std::string(a ? argv[a] : "gibbsflock");
      return tuning::run_tune(tune_opts, registry);
    }

    if (*plan) {
      const LoadedScene scene = load_scene(plan_args.file, scene_options(plan_args), registry);
      Simulation sim(scene, registry, 1);
      if (plan_out.empty()) plan_out = "results/plan-" + scene.params.get_string("name");
      bool found = plan_group.empty();
      for (const auto& g : sim.groups()) found = found || g.name == plan_group;
      if (!found) throw ConfigError(SourceLoc{"--group " + plan_group, 0, 0}, "", "no group named '" + plan_group + "'");
      prepare_output_dir(plan_out, plan_force);
      write_file_atomic((fs::path(plan_out) / "scene.json").string(), sim.scene_geometry_json());
      write_file_atomic((fs::path(plan_out) / "config.yaml").string(), effective_config_yaml(scene));
      nlohmann::json summary = nlohmann::json::object();
      for (const auto& g : sim.groups()) {
        if (!plan_group.empty() && g.name != plan_group) continue;
        const double t_end = std::min(g.reference->end_time(), 1e5);
        std::string csv = "t,px,py,pz,vx,vy,vz\n";
        double length = 0.0;
        Vec3 prev = g.reference->sample(0.0).p;
        for (const auto& [t, x] : g.reference->tabulate(sim.dt(), t_end)) {
          csv += format_double(t);
          for (const Vec3* v : {&x.p, &x.v})
            for (int a = 0; a < 3; ++a) csv += "," + format_double((*v)[a]);
          csv += "\n";
          length += (x.p - prev).norm();
          prev = x.p;
        }
        write_file_atomic((fs::path(plan_out) / ("reference_" + g.name + ".csv")).string(), csv);
        summary[g.name] = {{"reference", g.reference->type_name()}, {"build_seconds", g.reference_build_seconds},
                           {"end_time", t_end}, {"length", length}};
        std::cout << g.name << ": " << g.reference->type_name() << " reference, " << fmt(length, 2) << " m, ends at t = "
                  << fmt(t_end, 1) << " s, built in " << fmt(g.reference_build_seconds, 3) << " s\n";
      }
      write_file_atomic((fs::path(plan_out) / "plan.json").string(), summary.dump(2) + "\n");
      std::cout << "plan: " << plan_out << "\n";
      return plan_figures ? make_figures(plan_out) : kOk;
    }

    if (*compare) {
      auto controllers = split_list(cmp_controllers);
      tuning::TunedComparison tuned;
      if (!cmp_tuned.empty()) tuned = tuning::add_tuned_controllers(split_list(cmp_tuned), controllers);
      if (controllers.empty()) throw ConfigError(SourceLoc{"--controllers", 0, 0}, "", "no controller given");
      for (size_t a = 0; a < controllers.size(); ++a)
        for (size_t b = a + 1; b < controllers.size(); ++b)
          if (controllers[a] == controllers[b])
            throw ConfigError(SourceLoc{"--controllers", 0, 0}, "", "controller '" + controllers[a] + "' is listed twice");
      const auto seeds = parse_seeds(cmp_seeds);
      std::vector<BatchJob> jobs;
      std::string scene_name;
      for (const auto& c : controllers)
        for (uint64_t seed : seeds) {
          SceneArgs a = cmp_args;
          a.controller = c;
          a.seed = static_cast<int64_t>(seed);
          SceneOptions o = scene_options(a);
          o.preset_files = tuned.preset_files;
          if (const auto g = tuned.group_controllers.find(c); g != tuned.group_controllers.end()) o.group_controllers = g->second;
          BatchJob job{load_scene(a.file, o, registry), ""};
          scene_name = job.scene.params.get_string("name");
          jobs.push_back(std::move(job));
        }
      if (cmp_out.empty()) cmp_out = "results/compare-" + scene_name;
      prepare_output_dir(cmp_out, cmp_force);
      ComparisonInput in;
      in.scene_name = scene_name;
      in.seeds = seeds;
      in.controllers = controllers;
      size_t k = 0;
      for (const auto& c : controllers) {
        in.dirs.emplace_back();
        for (uint64_t seed : seeds) {
          const std::string rel = c + "/seed" + std::to_string(seed);
          jobs[k++].out_dir = (fs::path(cmp_out) / rel).string();
          in.dirs.back().push_back(rel);
        }
      }
      if (!cmp_quiet)
        for (const auto& [label, file] : tuned.sources) std::cerr << "compare: " << label << " = " << file << "\n";
      const auto results = run_batch(jobs, registry, cmp_parallel, cmp_force, batch_progress(cmp_quiet));
      k = 0;
      for (size_t c = 0; c < controllers.size(); ++c) {
        in.results.emplace_back();
        for (size_t s = 0; s < seeds.size(); ++s) in.results.back().push_back(results[k++]);
      }
      write_comparison(cmp_out, in);
      std::ifstream md(fs::path(cmp_out) / "comparison.md");
      std::cout << md.rdbuf() << "\ncomparison: " << cmp_out << "/comparison.json, comparison.md\n";
      return cmp_no_figures ? kOk : make_figures(cmp_out);
    }

    if (*run && sweep.empty() && (!run_seeds.empty() || !sweep_labels.empty() || !sweep_label_name.empty()))
      throw ConfigError(SourceLoc{"run", 0, 0}, "", "--seeds, --sweep-labels and --sweep-name go with --sweep");
    if (*run && !sweep.empty() && run_args.seed >= 0)
      throw ConfigError(SourceLoc{"--seed", 0, 0}, "", "with --sweep use --seeds");
    if (*run && run_args.file.empty() && (sweep.rfind("scene=", 0) != 0))
      throw ConfigError(SourceLoc{"run", 0, 0}, "", "a scene file is required (or --sweep scene=A.yaml,B.yaml)");
    if (*run && !sweep.empty()) {
      const auto eq = sweep.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ConfigError(SourceLoc{"--sweep " + sweep, 0, 0}, "", "expected PATH=V1,V2,...");
      const std::string path = sweep.substr(0, eq);
      const auto values = split_list(sweep.substr(eq + 1));
      // `scene=A.yaml,B.yaml` sweeps over scene files (e.g. the scalability family).
      const bool over_scenes = path == "scene";
      const auto labels = sweep_labels.empty() ? values : split_list(sweep_labels);
      if (labels.size() != values.size())
        throw ConfigError(SourceLoc{"--sweep-labels " + sweep_labels, 0, 0}, "", "needs one label per sweep value");
      if (values.empty()) throw ConfigError(SourceLoc{"--sweep " + sweep, 0, 0}, "", "no values given");
      std::vector<uint64_t> seeds;
      if (!run_seeds.empty()) seeds = parse_seeds(run_seeds);
      std::vector<BatchJob> jobs;
      SweepInput in;
      in.parameter = sweep_label_name.empty() ? path : sweep_label_name;
      in.values = labels;
      for (const auto& v : values) {
        in.dirs.emplace_back();
        const std::vector<uint64_t> ss = seeds.empty() ? std::vector<uint64_t>{0} : seeds;
        for (uint64_t seed : ss) {
          SceneArgs a = run_args;
          if (over_scenes) a.file = v;
          else a.sets.push_back(path + "=" + v);
          if (!seeds.empty()) a.seed = static_cast<int64_t>(seed);
          BatchJob job{load_scene(a.file, scene_options(a), registry), ""};
          in.scene_name = job.scene.params.get_string("name");
          if (in.seeds.size() < ss.size()) in.seeds.push_back(static_cast<uint64_t>(job.scene.params.get_int("seed")));
          jobs.push_back(std::move(job));
        }
      }
      if (out_dir.empty()) out_dir = "results/sweep-" + in.scene_name;
      prepare_output_dir(out_dir, force);
      size_t k = 0;
      for (size_t v = 0; v < values.size(); ++v)
        for (uint64_t seed : in.seeds) {
          const std::string rel = "value" + std::to_string(v) + "/seed" + std::to_string(seed);
          jobs[k++].out_dir = (fs::path(out_dir) / rel).string();
          in.dirs[v].push_back(rel);
        }
      const auto results = run_batch(jobs, registry, threads, force, batch_progress(quiet));
      k = 0;
      for (size_t v = 0; v < values.size(); ++v) {
        in.results.emplace_back();
        for (size_t s = 0; s < in.seeds.size(); ++s) in.results.back().push_back(results[k++]);
      }
      write_sweep(out_dir, in);
      std::ifstream md(fs::path(out_dir) / "sweep.md");
      std::cout << md.rdbuf() << "\nsweep: " << out_dir << "/sweep.json, sweep.md\n";
      return run_figures ? make_figures(out_dir) : kOk;
    }

    if (*run) {
      const LoadedScene scene = load_scene(run_args.file, scene_options(run_args), registry);
      if (out_dir.empty()) {
        out_dir = "results/" + scene.params.get_string("name") +
                  (run_args.controller.empty() ? "" : "-" + run_args.controller) + "-seed" +
                  std::to_string(scene.params.get_int("seed"));
      }
      RunOptions opts;
      opts.out_dir = out_dir;
      opts.force = force;
      opts.threads = threads;
      opts.progress = progress_printer(quiet);
      const RunResult r = run_scene(scene, registry, opts);
      print_summary(r.metrics_json, r.out_dir);
      return run_figures ? make_figures(r.out_dir) : kOk;
    }
  } catch (const ConfigError& e) {
    return report(e, kBadInput);
  } catch (const PluginLoadError& e) {
    return report(e, kPluginLoad);
  } catch (const OutputError& e) {
    return report(e, kOutput);
  } catch (const RunError& e) {
    return report(e, kRunFault);
  } catch (const RunErrorInBatch& e) {
    return report(e, kRunFault);
  } catch (const std::exception& e) {
    return report(e, kRunFault);
  }
  return kOk;
}
