// gibbsflock run SCENE [...]: one run; with --sweep PATH=V1,V2,... one run per value and seed.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "experiments.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/run.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::cli {

namespace {

struct RunArgs {
  SceneArgs scene;
  std::string out;
  bool force = false, quiet = false, figures = false, check_plugins = false;
  int threads = default_threads();
  std::string commands = "in-process";
  SweepSpec sweep;
};

void add_run_options(CLI::App& run, RunArgs& a) {
  add_scene_args(&run, a.scene, false);  // optional with --sweep scene=...
  run.add_option("--out", a.out, "result folder (default results/<scene>[-<controller>]-seed<N>)");
  run.add_flag("--force", a.force, "replace an existing result folder");
  run.add_option("--threads", a.threads, "threads across robots (default: all cores)")->check(CLI::PositiveNumber);
  run.add_flag("--quiet", a.quiet, "no progress output");
  run.add_option("--commands", a.commands,
                 "where the commands come from: in-process (one controller per robot, the default) or nodes (one "
                 "robot's node per robot, as each process of `launch --transport dds` computes them; same result)");
  run.add_option("--sweep", a.sweep.sweep, "PATH=V1,V2,...: one run per value (and per seed of --seeds); writes sweep.json/.md");
  run.add_option("--sweep-labels", a.sweep.labels, "with --sweep: labels of the values for tables and plots (e.g. 2,4,6,8)");
  run.add_option("--sweep-name", a.sweep.label_name, "with --sweep: name of the swept quantity (e.g. robots_per_group)");
  run.add_option("--seeds", a.sweep.seeds, "with --sweep: seeds, e.g. 1-5 (default: the scene's)");
  run.add_flag("--figures", a.figures, "write the figures (scripts/figures.py) into the result folder");
  run.add_flag("--check-plugins", a.check_plugins,
               "call every sampler and energy twice per call and compare (a plugin that is not a pure function of "
               "its inputs stops the run, exit 4, named); slower, same result otherwise");
}

void check_run_args(const RunArgs& a) {
  const SweepSpec& s = a.sweep;
  if (s.sweep.empty() && (!s.seeds.empty() || !s.labels.empty() || !s.label_name.empty()))
    throw ConfigError(SourceLoc{"run", 0, 0}, "", "--seeds, --sweep-labels and --sweep-name go with --sweep");
  if (!s.sweep.empty() && a.scene.seed >= 0) throw ConfigError(SourceLoc{"--seed", 0, 0}, "", "with --sweep use --seeds");
  if (a.scene.file.empty() && (s.sweep.rfind("scene=", 0) != 0))
    throw ConfigError(SourceLoc{"run", 0, 0}, "", "a scene file is required (or --sweep scene=A.yaml,B.yaml)");
  if (a.commands != "in-process" && a.commands != "nodes")
    throw ConfigError(SourceLoc{"--commands " + a.commands, 0, 0}, "", "expected in-process or nodes");
  if (!s.sweep.empty() && a.commands != "in-process")
    throw ConfigError(SourceLoc{"--commands", 0, 0}, "", "--commands goes with a single run, not with --sweep");
  if (a.check_plugins && (!s.sweep.empty() || a.commands != "in-process"))
    throw ConfigError(SourceLoc{"--check-plugins", 0, 0}, "",
                      "--check-plugins checks the in-process controllers of a single run (not with --sweep or --commands nodes)");
}

int run_sweep(const RunArgs& a, Registry& registry) {
  SweepPlan plan = expand_sweep(a.scene, a.sweep, registry);
  SweepInput& in = plan.input;
  const std::string out = a.out.empty() ? "results/sweep-" + in.scene_name : a.out;
  prepare_output_dir(out, a.force);
  assign_sweep_dirs(plan, out);
  const auto results = run_batch(plan.jobs, registry, a.threads, a.force, batch_progress(a.quiet));
  in.results = by_row(results, in.values.size(), in.seeds.size());
  write_sweep(out, in);
  std::ifstream md(fs::path(out) / "sweep.md");
  std::cout << md.rdbuf() << "\nsweep: " << out << "/sweep.json, sweep.md\n";
  return a.figures ? make_figures(out) : kOk;
}

int run_one(const RunArgs& a, Registry& registry) {
  const LoadedScene scene = load_scene(a.scene.file, scene_options(a.scene), registry);
  RunOptions opts;
  opts.out_dir = a.out.empty() ? default_out(a.scene, scene, "") : a.out;
  opts.force = a.force;
  opts.threads = a.threads;
  opts.commands = a.commands == "nodes" ? CommandSourceKind::kNodes : CommandSourceKind::kInProcess;
  opts.check_plugins = a.check_plugins;
  const auto progress = progress_printer(a.quiet);
  if (progress) opts.observers.push_back(progress.get());
  const RunResult r = run_scene(scene, registry, opts);
  print_summary(r.metrics, r.out_dir);
  return a.figures ? make_figures(r.out_dir) : kOk;
}

}  // namespace

Command run_command() {
  return options_command<RunArgs>("run", "run a scene and write metrics.json, trajectory.csv and config.yaml", kOrderRun,
                                  add_run_options, [](const RunArgs& a, Context& ctx) {
                                    check_run_args(a);
                                    return a.sweep.sweep.empty() ? run_one(a, ctx.registry) : run_sweep(a, ctx.registry);
                                  });
}

}  // namespace gibbsflock::cli
