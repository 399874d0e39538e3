// gibbsflock plan SCENE [--group NAME]: builds each group's reference and writes it
// (reference_<group>.csv, plan.json, scene.json, config.yaml, the figure).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/run.hpp"
#include "gibbsflock/simulator.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::cli {

namespace {

struct PlanArgs {
  SceneArgs scene;
  std::string group, out;
  bool force = false, figures = true;
};

void add_plan_options(CLI::App& plan, PlanArgs& a) {
  add_scene_args(&plan, a.scene);
  plan.add_option("--group", a.group, "only this group");
  plan.add_option("--out", a.out, "folder (default results/plan-<scene>)");
  plan.add_flag("--force", a.force, "replace an existing folder");
  plan.add_flag("!--no-figures", a.figures, "skip the figure");
}

// Writes one group's reference; returns its plan.json entry.
nlohmann::json write_reference(const Simulation& sim, const GroupRuntime& g, const std::string& out) {
  const double t_end = std::min(g.reference->end_time(), 1e5);
  double length = 0.0;
  const std::string csv = reference_csv(*g.reference, sim.dt(), t_end, &length);
  write_file_atomic((fs::path(out) / ("reference_" + g.name + ".csv")).string(), csv);
  std::cout << g.name << ": " << g.reference->type_name() << " reference, " << fmt(length, 2) << " m, ends at t = "
            << fmt(t_end, 1) << " s, built in " << fmt(g.reference_build_seconds, 3) << " s\n";
  return {{"reference", g.reference->type_name()}, {"build_seconds", g.reference_build_seconds},
          {"end_time", t_end}, {"length", length}};
}

int run_plan(const PlanArgs& a, Registry& registry) {
  const LoadedScene scene = load_scene(a.scene.file, scene_options(a.scene), registry);
  Simulation sim(scene, registry, 1);
  const std::string out = a.out.empty() ? "results/plan-" + scene.params.get_string("name") : a.out;
  bool found = a.group.empty();
  for (const auto& g : sim.groups()) found = found || g.name == a.group;
  if (!found) throw ConfigError(SourceLoc{"--group " + a.group, 0, 0}, "", "no group named '" + a.group + "'");
  prepare_output_dir(out, a.force);
  write_file_atomic((fs::path(out) / "scene.json").string(), scene_geometry_json(sim.scene()));
  write_file_atomic((fs::path(out) / "config.yaml").string(), effective_config_yaml(scene));
  nlohmann::json summary = nlohmann::json::object();
  for (const auto& g : sim.groups())
    if (a.group.empty() || g.name == a.group) summary[g.name] = write_reference(sim, g, out);
  write_file_atomic((fs::path(out) / "plan.json").string(), summary.dump(2) + "\n");
  std::cout << "plan: " << out << "\n";
  return a.figures ? make_figures(out) : kOk;
}

}  // namespace

Command plan_command() {
  return options_command<PlanArgs>("plan", "build each group's reference (e.g. OMPL through the openings) and write it",
                                   kOrderPlan, add_plan_options,
                                   [](const PlanArgs& a, Context& ctx) { return run_plan(a, ctx.registry); });
}

}  // namespace gibbsflock::cli
